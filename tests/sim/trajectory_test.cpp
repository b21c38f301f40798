#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/lie.hpp"
#include "sim/path_trajectory.hpp"

namespace livgo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

PathTrajectoryOptions handheld_options() { return PathTrajectoryOptions{}; }  // the defaults

PathTrajectoryOptions vehicle_options() {
  PathTrajectoryOptions o;
  o.style = MotionStyle::vehicle;
  o.waypoints = {0, 0, 0, 200, 0, 5, 260, 120, 12, 120, 180, 8, 0, 150, 2};  // hilly, 5 corners
  o.waypoint_dim = 3;
  o.height_m = 1.8;
  o.corner_blend_m = 20.0;
  o.duration_s = 120.0;
  o.accel_time_s = 6.0;
  o.speed_min_mps = 6.0;
  o.speed_max_mps = 12.0;
  return o;
}

PathTrajectoryOptions fixed_wing_options() {
  PathTrajectoryOptions o;
  o.style = MotionStyle::fixed_wing;
  o.waypoints = {0, 0, 100, 800, 0, 130, 800, 600, 160, 0, 600, 110};
  o.waypoint_dim = 3;
  o.height_m = 0.0;
  o.corner_blend_m = 150.0;
  o.duration_s = 200.0;
  o.accel_time_s = 8.0;
  o.speed_min_mps = 18.0;
  o.speed_max_mps = 25.0;
  return o;
}

PathTrajectoryOptions static_options() {
  PathTrajectoryOptions o;
  o.style = MotionStyle::stationary;
  o.duration_s = 20.0;
  return o;
}

// An open path walked back and forth (three passes in 120 s).
PathTrajectoryOptions open_path_options() {
  PathTrajectoryOptions o;
  o.waypoints = {0, 0, 20, 0, 30, 12};
  o.loop = false;
  o.duration_s = 120.0;
  return o;
}

struct StyleCase {
  std::string name;
  std::function<PathTrajectoryOptions()> options;
};
// Test names and ctest listings show the case name, not the struct's bytes.
void PrintTo(const StyleCase& c, std::ostream* os) { *os << c.name; }

std::vector<StyleCase> style_cases() {
  return {{"handheld", handheld_options},
          {"vehicle", vehicle_options},
          {"fixed_wing", fixed_wing_options},
          {"static", static_options},
          {"handheld_open_path", open_path_options}};
}

double roll_of(const Eigen::Matrix3d& R) { return std::atan2(R(2, 1), R(2, 2)); }
double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Times on a grid plus times just around every piece boundary the motion crosses.
std::vector<double> probe_times(const PathTrajectory& trajectory, double step) {
  std::vector<double> times;
  for (double t = 0.0; t <= trajectory.duration(); t += step) times.push_back(t);
  return times;
}

// Time at which the motion reaches arc length `sigma` (bisection; s(t) is increasing).
double time_at_arc_length(const PathTrajectory& trajectory, double sigma) {
  const SpeedProfile& speed = trajectory.speed_profile();
  double lo = 0.0, hi = speed.motion_time();
  const double target = sigma - trajectory.start_arc_length();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (speed.at(mid).s < target ? lo : hi) = mid;
  }
  return trajectory.motion_start() + 0.5 * (lo + hi);
}

// Every time a piece boundary (blend <-> leg) is crossed, over all passes of the path, and the
// ends of the speed ramps: where the motion is only finitely smooth.
std::vector<double> boundary_times(const PathTrajectory& trajectory) {
  std::vector<double> times;
  if (trajectory.options().style == MotionStyle::stationary) return times;
  const double t0 = trajectory.motion_start(), tm = trajectory.speed_profile().motion_time();
  const double ramp = trajectory.options().accel_time_s;
  for (double t : {t0, t0 + ramp, t0 + tm - ramp, t0 + tm}) times.push_back(t);
  const double travelled = trajectory.speed_profile().total_distance();
  const double length = trajectory.path().length();
  const double begin = trajectory.start_arc_length();
  for (double lap = 0.0; lap * length < begin + travelled; lap += 1.0) {
    for (double start : trajectory.path().piece_starts()) {
      const double sigma = lap * length + start;
      if (sigma > begin + 1e-6 && sigma < begin + travelled - 1e-6)
        times.push_back(time_at_arc_length(trajectory, sigma));
    }
  }
  std::sort(times.begin(), times.end());
  return times;
}

class TrajectoryStyleTest : public ::testing::TestWithParam<StyleCase> {
 protected:
  PathTrajectory trajectory_{GetParam().options()};
};

TEST_P(TrajectoryStyleTest, CentralDifferencesMatchAnalyticDerivatives) {
  // Central differences of p, v and R (omega from log(R(t-h)^T R(t+h)) / 2h), with one
  // Richardson step on the grid (error O(h^4)). At the blend <-> leg junctions plain central
  // differences with a tiny step: the path is C3 in arc length, so a fixed_wing's roll
  // acceleration (it needs d4p/ds4) steps there and no stencil beats first order.
  struct Worst {
    double v = 0.0, a = 0.0, w = 0.0;
  };
  auto differences = [&](double t, double h) {
    const KinematicState before = trajectory_.at(t - h), after = trajectory_.at(t + h);
    return std::array<Eigen::Vector3d, 3>{(after.p - before.p) / (2 * h),
                                          (after.v - before.v) / (2 * h),
                                          so3::log(before.R.transpose() * after.R) / (2 * h)};
  };
  auto check = [&](const std::vector<double>& times, double h, bool richardson) {
    Worst worst;
    for (double t : times) {
      if (t < 2 * h || t > trajectory_.duration() - 2 * h) continue;
      const KinematicState x = trajectory_.at(t);
      auto d = differences(t, h);
      if (richardson) {
        const auto coarse = differences(t, 2 * h);
        for (size_t i = 0; i < d.size(); ++i) d[i] = (4.0 * d[i] - coarse[i]) / 3.0;
      }
      worst.v = std::max(worst.v, (d[0] - x.v).norm() / (1.0 + x.v.norm()));
      worst.a = std::max(worst.a, (d[1] - x.a).norm() / (1.0 + x.a.norm()));
      worst.w = std::max(worst.w, (d[2] - x.omega).norm());
      EXPECT_LT((x.R.transpose() * x.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(x.R.determinant(), 1.0, 1e-12);
    }
    return worst;
  };
  const double h = 1e-3;
  const std::vector<double> junctions = boundary_times(trajectory_);
  std::vector<double> grid_times;  // those whose stencil does not straddle a junction
  for (double t : probe_times(trajectory_, 0.0173)) {
    const auto near = std::lower_bound(junctions.begin(), junctions.end(), t - 2 * h);
    if (near == junctions.end() || *near > t + 2 * h) grid_times.push_back(t);
  }
  const Worst grid = check(grid_times, h, true);
  EXPECT_LT(grid.v, 1e-8);
  EXPECT_LT(grid.a, 1e-8);
  EXPECT_LT(grid.w, 1e-8);
  const Worst junction = check(junctions, 1e-5, false);
  EXPECT_LT(junction.v, 1e-7);
  EXPECT_LT(junction.a, 1e-6);
  EXPECT_LT(junction.w, 2e-6);
  char text[160];
  std::snprintf(text, sizeof(text), "grid %.1e %.1e %.1e junction %.1e %.1e %.1e", grid.v, grid.a,
                grid.w, junction.v, junction.a, junction.w);
  RecordProperty("worst_v_a_w", text);
}

TEST_P(TrajectoryStyleTest, StartsAndEndsAtRestAndStaticPhasesAreStatic) {
  const auto& o = trajectory_.options();
  const KinematicState first = trajectory_.at(0.0);
  for (double t : {0.0, 0.5 * o.static_start_s, o.static_start_s, trajectory_.duration(),
                   trajectory_.duration() - 0.5 * o.static_end_s}) {
    const KinematicState x = trajectory_.at(t);
    EXPECT_EQ(x.v.norm(), 0.0) << "t=" << t;
    EXPECT_EQ(x.a.norm(), 0.0) << "t=" << t;
    EXPECT_EQ(x.omega.norm(), 0.0) << "t=" << t;
  }
  for (double t = 0.0; t <= o.static_start_s; t += 0.01) {
    const KinematicState x = trajectory_.at(t);
    EXPECT_EQ(x.p, first.p) << "t=" << t;
    EXPECT_EQ(x.R, first.R) << "t=" << t;
  }
  const KinematicState last = trajectory_.at(trajectory_.duration());
  for (double t = trajectory_.duration() - o.static_end_s; t <= trajectory_.duration(); t += 0.01) {
    const KinematicState x = trajectory_.at(t);
    EXPECT_EQ(x.p, last.p) << "t=" << t;
    EXPECT_EQ(x.R, last.R) << "t=" << t;
  }
  // Outside [0, duration]: clamped to the ends.
  EXPECT_EQ(trajectory_.at(-5.0).p, first.p);
  EXPECT_EQ(trajectory_.at(trajectory_.duration() + 5.0).p, last.p);
  // At rest the heading is the initial path direction.
  const Eigen::Vector3d d = trajectory_.path().at(trajectory_.start_arc_length()).tangent;
  EXPECT_NEAR(yaw_of(first.R), std::atan2(d.y(), d.x()), 1e-12);
  EXPECT_NEAR(roll_of(first.R), 0.0, 1e-12);
}

TEST_P(TrajectoryStyleTest, AccelerationAndRateHaveNoJumps) {
  const double dt = 1e-4;
  double worst_a = 0.0, worst_w = 0.0;
  for (double t = 0.0; t + dt <= trajectory_.duration(); t += 2e-3) {
    const KinematicState x = trajectory_.at(t), y = trajectory_.at(t + dt);
    worst_a = std::max(worst_a, (y.a - x.a).norm());
    worst_w = std::max(worst_w, (y.omega - x.omega).norm());
  }
  // Across the blend <-> leg junctions the jump must vanish with the step.
  double worst_junction = 0.0;
  for (double tb : boundary_times(trajectory_)) {
    const KinematicState x = trajectory_.at(tb - 1e-7), y = trajectory_.at(tb + 1e-7);
    worst_junction = std::max({worst_junction, (y.a - x.a).norm(), (y.omega - x.omega).norm()});
  }
  // Bounds: max jerk (handheld bob: 0.03 m * (2 pi 1.8 Hz)^3 = 41 m/s^3) times dt.
  EXPECT_LT(worst_a, 6e-3);
  EXPECT_LT(worst_w, 1e-3);
  EXPECT_LT(worst_junction, 1e-5);
}

TEST_P(TrajectoryStyleTest, Deterministic) {
  const PathTrajectory other(GetParam().options());
  for (double t = 0.0; t <= trajectory_.duration(); t += 1.37) {
    const KinematicState x = trajectory_.at(t), y = other.at(t), z = trajectory_.at(t);
    EXPECT_EQ(x.p, y.p);
    EXPECT_EQ(x.v, y.v);
    EXPECT_EQ(x.a, y.a);
    EXPECT_EQ(x.R, y.R);
    EXPECT_EQ(x.omega, y.omega);
    EXPECT_EQ(x.p, z.p);
    EXPECT_EQ(x.omega, z.omega);
  }
}

std::string style_name(const ::testing::TestParamInfo<StyleCase>& param_info) {
  return param_info.param.name;
}
INSTANTIATE_TEST_SUITE_P(Styles, TrajectoryStyleTest, ::testing::ValuesIn(style_cases()),
                         style_name);

TEST(PathTrajectory, CruiseSpeedStaysWithinBoundsAndUsesTheRange) {
  for (const auto& make : {handheld_options, vehicle_options, fixed_wing_options}) {
    const PathTrajectoryOptions o = make();
    const PathTrajectory trajectory(o);
    const double begin = o.static_start_s + o.accel_time_s;
    const double end = o.duration_s - o.static_end_s - o.accel_time_s;
    double lo = 1e9, hi = 0.0;
    for (double t = begin; t <= end; t += 0.05) {
      const KinematicState x = trajectory.at(t);
      // Handheld bob adds vertical speed: the walking speed is the horizontal one (flat path).
      const double speed = o.style == MotionStyle::handheld ? x.v.head<2>().norm() : x.v.norm();
      lo = std::min(lo, speed);
      hi = std::max(hi, speed);
    }
    EXPECT_GE(lo, o.speed_min_mps - 1e-9);
    EXPECT_LE(hi, o.speed_max_mps + 1e-9);
    EXPECT_GT(hi - lo, 0.4 * (o.speed_max_mps - o.speed_min_mps));
  }
}

TEST(PathTrajectory, SpeedRampsUpAndDownMonotonically) {
  const PathTrajectoryOptions o = vehicle_options();
  const PathTrajectory trajectory(o);
  double previous = 0.0;
  for (double t = o.static_start_s; t <= o.static_start_s + 0.5 * o.accel_time_s; t += 0.01) {
    const double speed = trajectory.at(t).v.norm();
    EXPECT_GE(speed, previous);
    previous = speed;
  }
  EXPECT_GT(previous, 0.0);
}

TEST(PathTrajectory, FixedWingTurnsAreCoordinated) {
  for (const bool clockwise : {false, true}) {
    PathTrajectoryOptions o = fixed_wing_options();
    o.waypoints = {0, 0, 800, 0, 800, 600, 0, 600};  // level at 120 m
    o.waypoint_dim = 2;
    o.height_m = 120.0;
    if (clockwise) o.waypoints = {0, 0, 0, 600, 800, 600, 800, 0};
    const PathTrajectory trajectory(o);
    double worst_lateral = 0.0, worst_formula = 0.0, max_bank = 0.0;
    for (double t = 0.0; t <= o.duration_s; t += 0.1) {
      const KinematicState x = trajectory.at(t);
      const Eigen::Vector3d f = x.R.transpose() * (x.a + Eigen::Vector3d(0, 0, kG));
      worst_lateral = std::max(worst_lateral, std::abs(f.y()));
      const double vh2 = x.v.head<2>().squaredNorm();
      if (vh2 < 1e-6) continue;
      const double yaw_rate = (x.v.x() * x.a.y() - x.v.y() * x.a.x()) / vh2;
      const double roll = roll_of(x.R);
      // ENU yaw is counter-clockwise: a left turn (yaw_rate > 0) banks left (roll < 0).
      worst_formula =
          std::max(worst_formula, std::abs(roll - std::atan(-std::sqrt(vh2) * yaw_rate / kG)));
      if (std::abs(yaw_rate) > 0.05) {
        EXPECT_EQ(roll<0.0, yaw_rate> 0.0) << "t=" << t;
      }
      max_bank = std::max(max_bank, clockwise ? roll : -roll);
    }
    EXPECT_LT(worst_lateral, 1e-9);
    EXPECT_LT(worst_formula, 1e-9);
    EXPECT_GT(max_bank, 10.0 * kPi / 180.0);  // it does bank, and the right way
  }
}

TEST(PathTrajectory, FixedWingClimbingTurnsStayCoordinatedAndPitchFollowsClimb) {
  const PathTrajectory trajectory(fixed_wing_options());
  for (double t = 0.0; t <= trajectory.duration(); t += 0.1) {
    const KinematicState x = trajectory.at(t);
    const Eigen::Vector3d f = x.R.transpose() * (x.a + Eigen::Vector3d(0, 0, kG));
    EXPECT_LT(std::abs(f.y()), 1e-9) << "t=" << t;
    if (x.v.norm() > 1.0) {
      // The nose (body x) points along the velocity.
      EXPECT_LT((x.R.col(0) - x.v.normalized()).norm(), 1e-9) << "t=" << t;
    }
  }
}

TEST(PathTrajectory, VehicleStaysOnTheRoadAtHeight) {
  const PathTrajectoryOptions o = vehicle_options();
  const PathTrajectory trajectory(o);
  for (double t = 0.0; t <= o.duration_s; t += 0.25) {
    const KinematicState x = trajectory.at(t);
    EXPECT_NEAR(roll_of(x.R), 0.0, 1e-12);
    if (x.v.norm() > 0.5) {
      EXPECT_LT((x.R.col(0) - x.v.normalized()).norm(), 1e-9);
    }
  }
  // Starts on the first leg just after the rounded first corner, at height above the waypoint.
  const Eigen::Vector3d p0(0, 0, 1.8), p1(200, 0, 6.8);
  const Eigen::Vector3d start = trajectory.at(0.0).p;
  EXPECT_LT(((start - p0).normalized() - (p1 - p0).normalized()).norm(), 1e-12);
  EXPECT_NEAR((start - p0).norm(), o.corner_blend_m, 1e-9);
}

TEST(PathTrajectory, HandheldSwaysAndBobsOnlyWhileWalking) {
  PathTrajectoryOptions o = handheld_options();
  const PathTrajectory trajectory(o);
  double max_roll = 0.0, max_dz = 0.0;
  const double z_path = o.height_m;
  for (double t = 10.0; t <= 40.0; t += 0.01) {
    const KinematicState x = trajectory.at(t);
    max_roll = std::max(max_roll, std::abs(roll_of(x.R)));
    max_dz = std::max(max_dz, std::abs(x.p.z() - z_path));
  }
  EXPECT_NEAR(max_roll, o.handheld.roll_deg * kPi / 180.0, 0.1 * kPi / 180.0);
  EXPECT_NEAR(max_dz, o.handheld.bob_m, 1e-3);
  EXPECT_DOUBLE_EQ(trajectory.at(0.0).p.z(), z_path);
  EXPECT_DOUBLE_EQ(trajectory.at(o.duration_s).p.z(), z_path);
}

TEST(PathTrajectory, OpenPathGoesBackAndForthThroughTheWaypoints) {
  const PathTrajectoryOptions o = open_path_options();
  const PathTrajectory trajectory(o);
  const double h = o.height_m;
  // Starts exactly at the first waypoint, heading to the second.
  EXPECT_LT((trajectory.at(0.0).p - Eigen::Vector3d(0, 0, h)).norm(), 1e-9);
  EXPECT_NEAR(yaw_of(trajectory.at(0.0).R), 0.0, 1e-12);
  // Passes (on straight parts) through the last waypoint, then comes back through the first.
  const Eigen::Vector3d last(30, 12, h), first(0, 0, h);
  const PathPoint on_path = trajectory.path().at(trajectory.start_arc_length());
  EXPECT_LT((on_path.p - first).norm(), 1e-9);
  double closest_last = 1e9, closest_first_later = 1e9;
  for (double t = 0.0; t <= o.duration_s; t += 0.002) {
    const Eigen::Vector3d p = trajectory.at(t).p;
    const Eigen::Vector3d flat(p.x(), p.y(), h);
    closest_last = std::min(closest_last, (flat - last).norm());
    if (t > 30.0) closest_first_later = std::min(closest_first_later, (flat - first).norm());
  }
  EXPECT_LT(closest_last, 2e-3);
  EXPECT_LT(closest_first_later, 2e-3);
  // The path is the polyline, forward then reversed: after turning around at the far end it
  // comes back over the middle waypoint heading the other way.
  bool forward = false, backward = false;
  for (double t = 0.0; t <= o.duration_s; t += 0.002) {
    const KinematicState x = trajectory.at(t);
    if (std::abs(x.p.x() - 10.0) < 0.01 && std::abs(x.p.y()) < 1e-9) {
      (x.v.x() > 0 ? forward : backward) = true;
    }
  }
  EXPECT_TRUE(forward);
  EXPECT_TRUE(backward);
}

TEST(PathTrajectory, ClosedLoopIsContinuousAcrossTheWrap) {
  PathTrajectoryOptions o = handheld_options();
  o.duration_s = 200.0;  // several laps of the 100 m rectangle
  const PathTrajectory trajectory(o);
  const SmoothPath& path = trajectory.path();
  const double L = path.length();
  const PathPoint a = path.at(L - 1e-9), b = path.at(0.0), c = path.at(L + 1e-9);
  EXPECT_LT((a.p - b.p).norm(), 1e-8);
  EXPECT_LT((a.tangent - c.tangent).norm(), 1e-8);
  EXPECT_LT((a.curvature - c.curvature).norm(), 1e-6);
  EXPECT_GT(trajectory.speed_profile().total_distance(), 2.0 * L);
}

TEST(PathTrajectory, StaticStyleNeedsNoPath) {
  PathTrajectoryOptions o = static_options();
  o.waypoints = {5, 6, 7};
  o.waypoint_dim = 3;
  const PathTrajectory trajectory(o);
  const KinematicState x = trajectory.at(3.0);
  EXPECT_EQ(x.p, Eigen::Vector3d(5, 6, 7 + o.height_m));
  EXPECT_EQ(x.R, Eigen::Matrix3d::Identity());
  EXPECT_EQ(x.v.norm() + x.a.norm() + x.omega.norm(), 0.0);
}

TEST(PathTrajectory, ArcLengthParametrisationIsExact) {
  const PathTrajectory trajectory(vehicle_options());
  const SmoothPath& path = trajectory.path();
  // Unit tangent; curvature orthogonal to it; chord ~ arc over tiny steps.
  for (double s = 0.0; s < path.length(); s += 0.731) {
    const PathPoint p = path.at(s), q = path.at(s + 1e-3);
    EXPECT_NEAR(p.tangent.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.tangent.dot(p.curvature), 0.0, 1e-12);
    EXPECT_NEAR((q.p - p.p).norm(), 1e-3, 1e-9);
    EXPECT_LT(((q.p - path.at(s - 1e-3).p) / 2e-3 - p.tangent).norm(), 1e-7);
    EXPECT_LT(((q.tangent - path.at(s - 1e-3).tangent) / 2e-3 - p.curvature).norm(), 1e-6);
    EXPECT_LT(((q.curvature - path.at(s - 1e-3).curvature) / 2e-3 - p.curvature_rate).norm(), 1e-5);
  }
}

TEST(PathTrajectory, RejectsInvalidOptions) {
  auto rejects = [](const std::function<void(PathTrajectoryOptions&)>& edit, const char* key) {
    PathTrajectoryOptions o;
    edit(o);
    try {
      PathTrajectory trajectory(o);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted invalid " << key;
  };
  rejects([](auto& o) { o.waypoints = {0, 0, 1}; }, "waypoints");
  rejects([](auto& o) { o.waypoints = {0, 0, 0, 0, 5, 5}; }, "waypoints");     // duplicate
  rejects([](auto& o) { o.waypoints = {0, 0, 10, 0, 0, 0.5}; }, "waypoints");  // 177 deg turn
  rejects([](auto& o) { o.waypoints = {0, 0, 10, 0}; }, "waypoints");          // loop of 2
  rejects([](auto& o) { o.waypoint_dim = 4; }, "waypoint_dim");
  rejects(
      [](auto& o) {
        o.static_start_s = 59.5;
        o.static_end_s = 1;
      },
      "duration_s");
  rejects(
      [](auto& o) {
        o.speed_min_mps = 2;
        o.speed_max_mps = 1;
      },
      "speed_max_mps");
  rejects([](auto& o) { o.accel_time_s = 0; }, "accel_time_s");
  // An open collinear path is fine: the turn-arounds take the 180-degree reversals.
  PathTrajectoryOptions o;
  o.waypoints = {0, 0, 10, 0, 20, 0};
  o.loop = false;
  EXPECT_NO_THROW(PathTrajectory trajectory(o));
}

TEST(PathTrajectory, OptionsBindToYaml) {
  const Config config = Config::from_string(R"(
trajectory:
  style: fixed_wing
  waypoints: [[0, 0, 100], [500, 0, 120], [500, 400, 140]]
  waypoint_dim: 3
  loop: false
  follow_z: false
  height_m: 2.0
  corner_blend_m: 40
  turnaround_m: 200
  duration_s: 90
  static_start_s: 0
  static_end_s: 0
  accel_time_s: 5
  speed_min_mps: 15
  speed_max_mps: 20
  speed_period_s: 30
  gravity_mps2: 9.8
  handheld:
    roll_deg: 1
    pitch_deg: 1
    yaw_deg: 1
    yaw_frequency_hz: 0.3
    step_frequency_hz: 2.0
    bob_m: 0.02
)",
                                            "sim.yaml");
  const auto o = config.get<PathTrajectoryOptions>("trajectory");
  EXPECT_EQ(o.style, MotionStyle::fixed_wing);
  EXPECT_EQ(o.waypoints.size(), 9u);
  EXPECT_EQ(o.waypoint_dim, 3);
  EXPECT_FALSE(o.loop);
  EXPECT_FALSE(o.follow_z);
  EXPECT_DOUBLE_EQ(o.turnaround_m, 200.0);
  EXPECT_DOUBLE_EQ(o.handheld.bob_m, 0.02);
  const PathTrajectory trajectory(o);
  EXPECT_NEAR(trajectory.at(0.0).p.z(), 102.0, 1e-12);  // level at the first waypoint + height
  EXPECT_NEAR(trajectory.at(45.0).p.z(), 102.0, 1e-12);

  const Config stat = Config::from_string("trajectory: {style: static}\n", "s.yaml");
  EXPECT_EQ(stat.get<PathTrajectoryOptions>("trajectory").style, MotionStyle::stationary);
  const Config bad = Config::from_string("trajectory: {speed_mx: 3}\n", "s.yaml");
  EXPECT_THROW(bad.get<PathTrajectoryOptions>("trajectory"), Error);

  ConfigWriter writer;
  PathTrajectoryOptions defaults;
  writer.add("trajectory", defaults);
  const auto again =
      Config::from_string(writer.yaml(), "w.yaml").get<PathTrajectoryOptions>("trajectory");
  EXPECT_EQ(again.waypoints, defaults.waypoints);
  EXPECT_EQ(again.style, defaults.style);
}

TEST(PathTrajectory, EvaluationIsCheap) {
  const auto trajectory = make_path_trajectory(vehicle_options());
  const int n = 200000;
  double sink = 0.0;
  const auto begin = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) sink += trajectory->at(120.0 * i / n).p.x();
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count() /
      n;
  EXPECT_GT(sink, 0.0);
  // Generous: the machine is shared. Typical is ~1 us.
  EXPECT_LT(us, 20.0) << us << " us per call";
  RecordProperty("us_per_call", std::to_string(us));
}

}  // namespace
}  // namespace livgo::sim
