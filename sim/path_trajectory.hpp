#pragma once
// Ground-truth motion along waypoints, smooth and exactly differentiable, for the simulator.
//
// PathTrajectory composes three pieces, each with one job:
//   SmoothPath    geometry: straight legs between the waypoints, each corner rounded by a
//                 degree-7 Bezier blend whose curvature and curvature rate vanish where it meets
//                 the legs (so position is C3 in arc length), parametrised by arc length.
//   SpeedProfile  time law along the path: smooth ramp-up from rest, cruise speed varying
//                 slowly within [speed_min, speed_max], smooth stop.
//   attitude      per style (handheld, vehicle, fixed_wing, static) as Euler angles whose rates
//                 are analytic, so omega is exact.
//
// Conventions. World W is ENU (z up); body I is forward-left-up. W_R_I = Rz(yaw) Ry(pitch)
// Rx(roll) (intrinsic z-y'-x''); yaw is counter-clockwise from east; by the right-hand rule about
// the left axis a positive pitch is nose DOWN (so climbing at angle gamma is pitch = -gamma);
// a positive roll is right side down. omega_body = E(roll, pitch) [roll', pitch', yaw'].
//
// Heading is the direction of the path tangent, not of the velocity: the two agree whenever the
// body moves (speed is never negative), and at rest the heading is simply held where the path
// is, which is the initial path direction during static_start_s.
//
// Styles. handheld: yaw = heading + sway, roll and pitch = sway only (the rig is held level
// on slopes), plus a vertical bob; sway and bob fade in and out with the speed ramps. vehicle:
// yaw = heading, pitch follows the road grade, roll 0. fixed_wing: nose along the velocity
// (yaw = heading, pitch = -climb angle), roll such that the specific force has no component
// along the wings (exact coordinated flight; roll = atan(-v yaw_rate / g) in a level turn, so a
// left turn banks left, roll < 0). static: at rest at the start of the path for the whole
// duration (no waypoints needed: then at the first waypoint, or the origin, yaw 0).
//
// Paths. Closed loops (loop: true) repeat as long as the duration lasts; they start where the
// rounded corner at the first waypoint meets the first leg. Open paths start exactly at the
// first waypoint; past the last one they come back along the same legs in reverse, turning
// around through a small loop just beyond each end (an equilateral triangle of side
// turnaround_m, rounded), and so on: the same back-and-forth whatever the style. Waypoint z is
// followed (or not, follow_z) and height_m added; 2-D waypoints have z = 0.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "core/config.hpp"
#include "sim/trajectory.hpp"

namespace livgo::sim {

enum class MotionStyle { handheld, vehicle, fixed_wing, stationary };  // YAML: ..., static

// Sway of a walking person holding the rig; all of it fades in and out with the speed ramps.
struct HandheldMotionOptions {
  double roll_deg = 2.0;   // side to side, at half the step frequency (one sway per stride)
  double pitch_deg = 1.5;  // nodding, at the step frequency
  double yaw_deg = 3.0;    // looking around, at yaw_frequency_hz
  double yaw_frequency_hz = 0.5;
  double step_frequency_hz = 1.8;
  double bob_m = 0.03;  // vertical bob amplitude, at the step frequency

  void bind(ConfigSection& s);
};

struct PathTrajectoryOptions {
  MotionStyle style = MotionStyle::handheld;
  // Flat list of waypoint coordinates, waypoint_dim numbers each. YAML may give it as rows,
  // [[0, 0], [30, 0], ...]; the config layer flattens them, hence waypoint_dim.
  std::vector<double> waypoints{0, 0, 30, 0, 30, 20, 0, 20};
  int waypoint_dim = 2;  // 2: [x, y] (z = 0), 3: [x, y, z]
  bool loop = true;
  bool follow_z = true;         // false: every waypoint at the first one's z (a level path)
  double height_m = 1.5;        // added to the waypoint z: rig height above ground / altitude
  double corner_blend_m = 3.0;  // corners are rounded from this far before to this far after
  double turnaround_m = 6.0;    // size of the turn-around loop at the ends of an open path
  double duration_s = 60.0;
  double static_start_s = 2.0;  // standing still first (IMU initialisation)
  double static_end_s = 1.0;
  double accel_time_s = 3.0;  // length of the speed ramp-up and of the final slow-down
  double speed_min_mps = 1.0;
  double speed_max_mps = 1.6;
  double speed_period_s = 20.0;  // main period of the cruise-speed variation
  double gravity_mps2 = 9.81;    // for fixed_wing's coordinated turns
  HandheldMotionOptions handheld;

  void bind(ConfigSection& s);
};

// Distance travelled and speed along the path, with the derivatives the kinematics need.
struct PathMotion {
  double s = 0.0;    // distance travelled, m
  double v = 0.0;    // ds/dt
  double dv = 0.0;   // d2s/dt2
  double ddv = 0.0;  // d3s/dt3
  double e = 0.0;    // motion envelope: 0 at rest, 1 cruising (scales the handheld sway)
  double de = 0.0;
  double dde = 0.0;
};

// v(tau) = e(tau) c(tau): e is the product of a quintic smoothstep ramp-up over accel_time and
// its mirror at the end, c = a sum of three slow sinusoids kept within [min, max]. s(tau) is
// integrated by 8-point Gauss-Legendre from knots placed at every ramp boundary, so that each
// quadrature interval sees an analytic integrand (error at round-off level).
class SpeedProfile {
 public:
  SpeedProfile() = default;
  SpeedProfile(double motion_time_s, double accel_time_s, double speed_min_mps,
               double speed_max_mps, double speed_period_s);

  // tau is time since the start of the motion, clamped to [0, motion_time].
  PathMotion at(double tau) const;
  double motion_time() const { return motion_time_; }
  double total_distance() const { return knot_s_.empty() ? 0.0 : knot_s_.back(); }

 private:
  double speed(double tau) const;
  double integrate(double tau0, double tau1) const;

  double motion_time_ = 0.0;
  double accel_time_ = 1.0;
  double mid_ = 0.0;
  double amp_ = 0.0;
  std::array<double, 3> omega_{};
  std::array<double, 3> weight_{};
  std::array<double, 3> phase_{};
  std::vector<double> knot_tau_;
  std::vector<double> knot_s_;
};

// A point of the path at arc length sigma, with its derivatives with respect to sigma.
struct PathPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();        // dp/ds, unit
  Eigen::Vector3d curvature = Eigen::Vector3d::Zero();       // d2p/ds2
  Eigen::Vector3d curvature_rate = Eigen::Vector3d::Zero();  // d3p/ds3
};

// A closed polygon with rounded corners. Corner i is rounded from A = V_i - r_i d_in to
// B = V_i + r_i d_out, r_i = min(blend_m, caps[i], 0.45 * each adjacent leg), by a Bezier curve
// of degree 7 with its control points 0-3 on the incoming leg and 4-7 on the outgoing one: the
// first three derivatives at each end are along the leg, which makes the curvature and its rate
// vanish there. Peak curvature is 1.3-1.9 times that of the circular arc tangent at A and B.
// Inside a blend, arc length is inverted by Newton on a Gauss-Legendre arc-length integral.
class SmoothPath {
 public:
  SmoothPath() = default;
  // Throws Error if fewer than 3 vertices, a leg has zero length or is near vertical, or a corner
  // turns by more than 150 degrees.
  SmoothPath(const std::vector<Eigen::Vector3d>& vertices, const std::vector<double>& caps,
             double blend_m);

  // sigma is wrapped into [0, length()): the path is periodic.
  PathPoint at(double sigma) const;
  double length() const { return length_; }
  // Arc length where each piece (blend, leg, blend, ...) starts; the first is corner 0's blend.
  std::vector<double> piece_starts() const;
  // Arc length where leg i (from vertex i to vertex i+1) leaves the blend of corner i.
  double leg_start(size_t i) const;
  // Distance r_i from vertex i to where its rounding starts and ends.
  double blend_distance(size_t i) const { return blend_r_.at(i); }

 private:
  static constexpr int kSubdivisions = 16;  // of a blend's parameter, for the arc-length table
  struct Piece {
    double start = 0.0;
    double length = 0.0;
    bool is_blend = false;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();      // leg: start point
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // leg: unit direction
    // Blend: C(u) = sum_k c0.col(k) u^k on u in [0, 1], and its derivatives.
    Eigen::Matrix<double, 3, 8> c0 = Eigen::Matrix<double, 3, 8>::Zero();
    Eigen::Matrix<double, 3, 7> c1 = Eigen::Matrix<double, 3, 7>::Zero();  // C'
    Eigen::Matrix<double, 3, 6> c2 = Eigen::Matrix<double, 3, 6>::Zero();  // C''
    Eigen::Matrix<double, 3, 5> c3 = Eigen::Matrix<double, 3, 5>::Zero();  // C'''
    std::array<double, kSubdivisions + 1> table{};  // arc length at u = j / kSubdivisions
  };
  static Piece bezier(const Eigen::Vector3d& a, const Eigen::Vector3d& d_in,
                      const Eigen::Vector3d& b, const Eigen::Vector3d& d_out, double spacing);
  static Piece make_blend(const Eigen::Vector3d& a, const Eigen::Vector3d& d_in,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& d_out, double r);
  static double speed_along(const Piece& piece, double u);  // |C'(u)|
  static double arc_length(const Piece& piece, double u0, double u1);
  static PathPoint point(const Piece& piece, double u);            // at the blend's parameter u
  static PathPoint blend_point(const Piece& piece, double local);  // at arc length local

  std::vector<Piece> pieces_;
  std::vector<double> starts_;     // pieces_[i].start, for the binary search
  std::vector<size_t> leg_piece_;  // index of leg i in pieces_
  std::vector<double> blend_r_;
  double length_ = 0.0;
};

// The trajectory: rest for static_start_s, motion along the path, rest for static_end_s.
class PathTrajectory : public Trajectory {
 public:
  // Throws Error naming the offending key when the options do not describe a valid motion.
  explicit PathTrajectory(const PathTrajectoryOptions& options);

  KinematicState at(double t) const override;
  double duration() const override { return options_.duration_s; }

  const SmoothPath& path() const { return path_; }
  const SpeedProfile& speed_profile() const { return speed_; }
  // Arc length of the path where the motion starts.
  double start_arc_length() const { return start_sigma_; }
  // Time the motion starts (end of static_start_s).
  double motion_start() const { return options_.static_start_s; }
  const PathTrajectoryOptions& options() const { return options_; }

 private:
  struct Angles {
    Eigen::Vector3d value = Eigen::Vector3d::Zero();  // roll, pitch, yaw
    Eigen::Vector3d rate = Eigen::Vector3d::Zero();
  };
  static void validate(const PathTrajectoryOptions& o, size_t waypoint_count);
  void back_and_forth(const std::vector<Eigen::Vector3d>& points);
  Angles attitude(const PathMotion& m, const PathPoint& g, const KinematicState& x,
                  const Eigen::Vector3d& jerk, double tau) const;

  PathTrajectoryOptions options_;
  bool has_path_ = false;  // only `static` may go without (it then rests at rest_point_)
  Eigen::Vector3d rest_point_ = Eigen::Vector3d::Zero();
  SmoothPath path_;
  SpeedProfile speed_;
  double start_sigma_ = 0.0;
};

// The trajectory the options describe (throws Error as the constructor does).
std::unique_ptr<PathTrajectory> make_path_trajectory(const PathTrajectoryOptions& options);

}  // namespace livgo::sim
