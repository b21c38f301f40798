#include "sim/path_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace livgo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMaxTurnDeg = 150.0;  // sharper corners make the blend nearly cusp-like
constexpr double kMaxLegClimb = 0.95;  // |dz| of a unit leg direction; steeper has no heading
constexpr double kKnotSpacingS = 0.5;  // speed-profile quadrature intervals
constexpr double kLegShare = 0.45;     // at most this much of a leg goes to each corner's blend

// 8-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 15.
constexpr std::array<double, 4> kGaussX{0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                        0.9602898564975363};
constexpr std::array<double, 4> kGaussW{0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                        0.1012285362903763};

template <class F>
double gauss_legendre(double a, double b, const F& f) {
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  double sum = 0.0;
  for (size_t i = 0; i < kGaussX.size(); ++i) {
    sum += kGaussW[i] * (f(mid - half * kGaussX[i]) + f(mid + half * kGaussX[i]));
  }
  return sum * half;
}

// Quintic smoothstep and its first two derivatives: 0 -> 1 on [0, 1] with zero first and
// second derivatives at both ends, so that speed ramps keep acceleration and jerk continuous.
struct Ramp {
  double value, d1, d2;
};
Ramp smoothstep(double x) {
  if (x <= 0.0) return {0.0, 0.0, 0.0};
  if (x >= 1.0) return {1.0, 0.0, 0.0};
  const double y = 1.0 - x;
  return {x * x * x * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * x * x * y * y,
          60.0 * x * y * (1.0 - 2.0 * x)};
}

double binomial(int n, int k) {
  double out = 1.0;
  for (int i = 1; i <= k; ++i) out = out * (n - k + i) / i;
  return out;
}

template <int N>
Eigen::Vector3d horner(const Eigen::Matrix<double, 3, N>& c, double u) {
  Eigen::Vector3d out = c.col(N - 1);
  for (int k = N - 2; k >= 0; --k) out = out * u + c.col(k);
  return out;
}

Eigen::Vector3d horizontal_unit(const Eigen::Vector3d& d) {
  return Eigen::Vector3d(d.x(), d.y(), 0.0).normalized();
}

std::string fmt(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", x);
  return buffer;
}

[[noreturn]] void invalid(const std::string& key, const std::string& what) {
  throw Error("trajectory option '" + key + "': " + what);
}

std::vector<Eigen::Vector3d> parse_waypoints(const PathTrajectoryOptions& o) {
  if (o.waypoint_dim != 2 && o.waypoint_dim != 3) invalid("waypoint_dim", "must be 2 or 3");
  const size_t dim = static_cast<size_t>(o.waypoint_dim);
  if (o.waypoints.size() % dim != 0) {
    invalid("waypoints", std::to_string(o.waypoints.size()) + " numbers is not a whole number of " +
                             std::to_string(dim) + "-D points");
  }
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < o.waypoints.size(); i += dim) {
    points.emplace_back(o.waypoints[i], o.waypoints[i + 1], dim == 3 ? o.waypoints[i + 2] : 0.0);
  }
  const double level_z = points.empty() ? 0.0 : points.front().z();
  for (auto& p : points) p.z() = (o.follow_z ? p.z() : level_z) + o.height_m;
  for (size_t i = 1; i < points.size(); ++i) {
    if ((points[i] - points[i - 1]).norm() < 1e-6) {
      invalid("waypoints",
              "waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) + " coincide");
    }
  }
  return points;
}

// Equilateral triangle (side w) beyond `end`, reached heading along `outward`: the loop a path
// takes to come back along itself. Two 120-degree corners and two 30-degree ones.
std::array<Eigen::Vector3d, 2> turnaround(const Eigen::Vector3d& end,
                                          const Eigen::Vector3d& outward, double w) {
  const Eigen::Vector3d h = horizontal_unit(outward);
  const Eigen::Vector3d left(-h.y(), h.x(), 0.0);
  const double c = std::cos(30.0 * kDeg), s = std::sin(30.0 * kDeg);
  return {end + w * (c * h - s * left), end + w * (c * h + s * left)};
}

}  // namespace

// ---- options ----

void HandheldMotionOptions::bind(ConfigSection& s) {
  s.field("roll_deg", roll_deg, "side-to-side sway amplitude, at half the step frequency");
  s.field("pitch_deg", pitch_deg, "nodding amplitude, at the step frequency");
  s.field("yaw_deg", yaw_deg, "looking-around amplitude, at yaw_frequency_hz");
  s.field("yaw_frequency_hz", yaw_frequency_hz, "frequency of the yaw sway");
  s.field("step_frequency_hz", step_frequency_hz, "walking step frequency");
  s.field("bob_m", bob_m, "vertical bob amplitude, at the step frequency");
}

void PathTrajectoryOptions::bind(ConfigSection& s) {
  s.field("style", style,
          EnumNames<MotionStyle>{{"handheld", MotionStyle::handheld},
                                 {"vehicle", MotionStyle::vehicle},
                                 {"fixed_wing", MotionStyle::fixed_wing},
                                 {"static", MotionStyle::stationary}},
          "attitude style");
  s.field("waypoints", waypoints, "[[x, y], ...] or [[x, y, z], ...] in ENU, m");
  s.field("waypoint_dim", waypoint_dim, "2 or 3 numbers per waypoint");
  s.field("loop", loop, "closed loop; else back and forth along the path");
  s.field("follow_z", follow_z, "follow the waypoint z; else level at the first waypoint's z");
  s.field("height_m", height_m, "added to the waypoint z");
  s.field("corner_blend_m", corner_blend_m, "corners are rounded over this distance each side");
  s.field("turnaround_m", turnaround_m, "size of the turn-around loop at open path ends");
  s.field("duration_s", duration_s, "total duration");
  s.field("static_start_s", static_start_s, "standing still at the start");
  s.field("static_end_s", static_end_s, "standing still at the end");
  s.field("accel_time_s", accel_time_s, "duration of the speed ramp-up and slow-down");
  s.field("speed_min_mps", speed_min_mps, "lowest cruise speed");
  s.field("speed_max_mps", speed_max_mps, "highest cruise speed");
  s.field("speed_period_s", speed_period_s, "main period of the cruise speed variation");
  s.field("gravity_mps2", gravity_mps2, "gravity for coordinated turns");
  s.section("handheld", handheld);
}

// ---- SpeedProfile ----

SpeedProfile::SpeedProfile(double motion_time_s, double accel_time_s, double speed_min_mps,
                           double speed_max_mps, double speed_period_s)
    : motion_time_(motion_time_s),
      accel_time_(accel_time_s),
      mid_(0.5 * (speed_min_mps + speed_max_mps)),
      amp_(0.5 * (speed_max_mps - speed_min_mps)),
      // Incommensurate periods so the speed does not repeat; weights sum to 1 to stay in range.
      omega_{2 * kPi / speed_period_s, 2 * kPi / (0.618 * speed_period_s),
             2 * kPi / (1.618 * speed_period_s)},
      weight_{0.5, 0.3, 0.2},
      phase_{0.0, 2.1, 4.2} {
  // Knots at every ramp boundary, where the integrand stops being analytic.
  std::vector<double> breaks{0.0, motion_time_};
  for (double b : {accel_time_, motion_time_ - accel_time_})
    if (b > 0.0 && b < motion_time_) breaks.push_back(b);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  knot_tau_.push_back(0.0);
  knot_s_.push_back(0.0);
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double span = breaks[i + 1] - breaks[i];
    const int n = std::max(1, static_cast<int>(std::ceil(span / kKnotSpacingS)));
    for (int k = 1; k <= n; ++k) {
      const double tau = k == n ? breaks[i + 1] : breaks[i] + span * k / n;
      knot_s_.push_back(knot_s_.back() + integrate(knot_tau_.back(), tau));
      knot_tau_.push_back(tau);
    }
  }
}

double SpeedProfile::speed(double tau) const {
  const double env =
      smoothstep(tau / accel_time_).value * smoothstep((motion_time_ - tau) / accel_time_).value;
  double c = mid_;
  for (size_t k = 0; k < omega_.size(); ++k)
    c += amp_ * weight_[k] * std::sin(omega_[k] * tau + phase_[k]);
  return env * c;
}

double SpeedProfile::integrate(double tau0, double tau1) const {
  return gauss_legendre(tau0, tau1, [this](double tau) { return speed(tau); });
}

PathMotion SpeedProfile::at(double tau) const {
  PathMotion m;
  if (knot_tau_.size() < 2) return m;
  tau = std::clamp(tau, 0.0, motion_time_);
  const Ramp up = smoothstep(tau / accel_time_);
  const Ramp down = smoothstep((motion_time_ - tau) / accel_time_);
  const double ta = accel_time_, ta2 = accel_time_ * accel_time_;
  m.e = up.value * down.value;
  m.de = (up.d1 * down.value - up.value * down.d1) / ta;
  m.dde = (up.d2 * down.value - 2.0 * up.d1 * down.d1 + up.value * down.d2) / ta2;
  double c = mid_, dc = 0.0, ddc = 0.0;
  for (size_t k = 0; k < omega_.size(); ++k) {
    const double a = amp_ * weight_[k], w = omega_[k];
    const double sn = std::sin(w * tau + phase_[k]), cs = std::cos(w * tau + phase_[k]);
    c += a * sn;
    dc += a * w * cs;
    ddc -= a * w * w * sn;
  }
  m.v = m.e * c;
  m.dv = m.de * c + m.e * dc;
  m.ddv = m.dde * c + 2.0 * m.de * dc + m.e * ddc;
  const size_t k = static_cast<size_t>(std::upper_bound(knot_tau_.begin(), knot_tau_.end(), tau) -
                                       knot_tau_.begin());
  const size_t i = std::min(k == 0 ? 0 : k - 1, knot_tau_.size() - 2);
  m.s = knot_s_[i] + integrate(knot_tau_[i], tau);
  return m;
}

// ---- SmoothPath ----

SmoothPath::SmoothPath(const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<double>& caps, double blend_m) {
  const size_t n = vertices.size();
  if (n < 3) throw Error("trajectory path: a closed path needs at least 3 vertices");
  std::vector<Eigen::Vector3d> dir(n);
  std::vector<double> len(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d leg = vertices[(i + 1) % n] - vertices[i];
    len[i] = leg.norm();
    if (len[i] < 1e-6) throw Error("trajectory path: leg " + std::to_string(i) + " has no length");
    dir[i] = leg / len[i];
    if (std::abs(dir[i].z()) > kMaxLegClimb) {
      throw Error("trajectory path: leg " + std::to_string(i) + " is too steep (no heading)");
    }
  }
  std::vector<double> r(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t prev = (i + n - 1) % n;
    const double turn = std::acos(std::clamp(dir[prev].dot(dir[i]), -1.0, 1.0)) / kDeg;
    const double turn_h =
        std::acos(std::clamp(horizontal_unit(dir[prev]).dot(horizontal_unit(dir[i])), -1.0, 1.0)) /
        kDeg;
    if (std::max(turn, turn_h) > kMaxTurnDeg) {
      throw Error("trajectory path: the corner at vertex " + std::to_string(i) + " turns by " +
                  fmt(std::max(turn, turn_h)) + " deg (at most " + fmt(kMaxTurnDeg) +
                  "; add a waypoint)");
    }
    r[i] = std::min({blend_m, caps[i], kLegShare * len[prev], kLegShare * len[i]});
  }
  blend_r_ = r;
  double sigma = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const size_t prev = (i + n - 1) % n, next = (i + 1) % n;
    Piece blend = make_blend(vertices[i] - r[i] * dir[prev], dir[prev], vertices[i] + r[i] * dir[i],
                             dir[i], r[i]);
    blend.start = sigma;
    sigma += blend.length;
    pieces_.push_back(blend);
    Piece leg;
    leg.start = sigma;
    leg.length = len[i] - r[i] - r[next];
    leg.origin = vertices[i] + r[i] * dir[i];
    leg.direction = dir[i];
    sigma += leg.length;
    leg_piece_.push_back(pieces_.size());
    pieces_.push_back(leg);
  }
  length_ = sigma;
  for (const auto& p : pieces_) starts_.push_back(p.start);
}

SmoothPath::Piece SmoothPath::bezier(const Eigen::Vector3d& a, const Eigen::Vector3d& d_in,
                                     const Eigen::Vector3d& b, const Eigen::Vector3d& d_out,
                                     double spacing) {
  std::array<Eigen::Vector3d, 8> q;
  for (int i = 0; i < 4; ++i) {
    q[static_cast<size_t>(i)] = a + i * spacing * d_in;
    q[static_cast<size_t>(7 - i)] = b - i * spacing * d_out;
  }
  Piece piece;
  piece.is_blend = true;
  for (int k = 0; k < 8; ++k) {  // Bernstein to power basis
    for (int i = 0; i <= k; ++i) {
      const double sign = (k - i) % 2 == 0 ? 1.0 : -1.0;
      piece.c0.col(k) += sign * binomial(7, i) * binomial(7 - i, k - i) * q[static_cast<size_t>(i)];
    }
  }
  for (int k = 0; k < 7; ++k) piece.c1.col(k) = (k + 1) * piece.c0.col(k + 1);
  for (int k = 0; k < 6; ++k) piece.c2.col(k) = (k + 1) * piece.c1.col(k + 1);
  for (int k = 0; k < 5; ++k) piece.c3.col(k) = (k + 1) * piece.c2.col(k + 1);
  return piece;
}

SmoothPath::Piece SmoothPath::make_blend(const Eigen::Vector3d& a, const Eigen::Vector3d& d_in,
                                         const Eigen::Vector3d& b, const Eigen::Vector3d& d_out,
                                         double r) {
  // Control points 0-3 lie evenly on the incoming leg, 4-7 on the outgoing one (what zero C''
  // and C''' at the ends require), `spacing` apart. That one free parameter is chosen to
  // minimise the peak curvature rate (hence jerk and roll rate): about 0.28 r for gentle corners
  // down to 0.16 r for sharp ones. Golden-section search, so deterministic.
  auto peak_curvature_rate = [&](double spacing) {
    const Piece piece = bezier(a, d_in, b, d_out, spacing);
    double peak = 0.0;
    for (int j = 0; j <= 64; ++j) {
      peak = std::max(peak, point(piece, j / 64.0).curvature_rate.norm());
    }
    return peak;
  };
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.08 * r, hi = 0.32 * r;
  double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
  double f1 = peak_curvature_rate(x1), f2 = peak_curvature_rate(x2);
  for (int iteration = 0; iteration < 40; ++iteration) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - golden * (hi - lo), f1 = peak_curvature_rate(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + golden * (hi - lo), f2 = peak_curvature_rate(x2);
    }
  }
  Piece piece = bezier(a, d_in, b, d_out, 0.5 * (lo + hi));
  for (int j = 0; j < kSubdivisions; ++j) {
    piece.table[static_cast<size_t>(j + 1)] =
        piece.table[static_cast<size_t>(j)] +
        arc_length(piece, static_cast<double>(j) / kSubdivisions,
                   static_cast<double>(j + 1) / kSubdivisions);
  }
  piece.length = piece.table.back();
  return piece;
}

double SmoothPath::speed_along(const Piece& piece, double u) { return horner(piece.c1, u).norm(); }

double SmoothPath::arc_length(const Piece& piece, double u0, double u1) {
  return gauss_legendre(u0, u1, [&piece](double u) { return speed_along(piece, u); });
}

PathPoint SmoothPath::point(const Piece& piece, double u) {
  const Eigen::Vector3d d1 = horner(piece.c1, u);
  const Eigen::Vector3d d2 = horner(piece.c2, u);
  const Eigen::Vector3d d3 = horner(piece.c3, u);
  // Derivatives with respect to arc length by the chain rule, d/ds = (1/w) d/du, w = |C'|.
  const double w = d1.norm();
  const double wu = d1.dot(d2) / w;
  const double wuu = (d2.squaredNorm() + d1.dot(d3)) / w - wu * wu / w;
  const double w2 = w * w, w3 = w2 * w, w4 = w3 * w, w5 = w4 * w;
  PathPoint out;
  out.p = horner(piece.c0, u);
  out.tangent = d1 / w;
  out.curvature = d2 / w2 - d1 * (wu / w3);
  out.curvature_rate = d3 / w3 - d2 * (3.0 * wu / w4) - d1 * (wuu / w4) + d1 * (3.0 * wu * wu / w5);
  return out;
}

PathPoint SmoothPath::blend_point(const Piece& piece, double local) {
  const auto& table = piece.table;
  size_t j =
      static_cast<size_t>(std::upper_bound(table.begin(), table.end(), local) - table.begin());
  j = std::clamp<size_t>(j, 1, kSubdivisions) - 1;
  const double u0 = static_cast<double>(j) / kSubdivisions;
  const double u1 = static_cast<double>(j + 1) / kSubdivisions;
  double u = u0 + (u1 - u0) * (local - table[j]) / (table[j + 1] - table[j]);
  // Newton on arc length: converges quadratically; the tolerance is near round-off.
  const double tolerance = 1e-13 * std::max(1.0, piece.length);
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double residual = table[j] + arc_length(piece, u0, u) - local;
    if (std::abs(residual) <= tolerance) break;
    u = std::clamp(u - residual / speed_along(piece, u), u0, u1);
  }
  return point(piece, u);
}

PathPoint SmoothPath::at(double sigma) const {
  PathPoint out;
  if (pieces_.empty()) return out;
  sigma -= length_ * std::floor(sigma / length_);
  if (sigma >= length_ || sigma < 0.0) sigma = 0.0;
  const auto found = std::upper_bound(starts_.begin(), starts_.end(), sigma);
  const size_t k = static_cast<size_t>(found - starts_.begin());
  const Piece& piece = pieces_[k == 0 ? 0 : k - 1];
  const double local = sigma - piece.start;
  if (piece.is_blend) return blend_point(piece, local);
  out.p = piece.origin + local * piece.direction;
  out.tangent = piece.direction;
  return out;
}

std::vector<double> SmoothPath::piece_starts() const { return starts_; }

double SmoothPath::leg_start(size_t i) const { return pieces_.at(leg_piece_.at(i)).start; }

// ---- PathTrajectory ----

PathTrajectory::PathTrajectory(const PathTrajectoryOptions& options) : options_(options) {
  const auto& o = options_;
  const std::vector<Eigen::Vector3d> points = parse_waypoints(o);
  const bool moving = o.style != MotionStyle::stationary;
  validate(o, points.size());
  has_path_ = points.size() >= 2;
  if (!has_path_) {
    rest_point_ = points.empty() ? Eigen::Vector3d(0, 0, o.height_m) : points[0];
    return;
  }
  try {
    if (o.loop && points.size() >= 3) {
      const double inf = std::numeric_limits<double>::infinity();
      path_ = SmoothPath(points, std::vector<double>(points.size(), inf), o.corner_blend_m);
      start_sigma_ = path_.leg_start(0);
    } else {
      back_and_forth(points);
    }
  } catch (const Error& e) {
    invalid("waypoints", e.what());
  }
  if (moving) {
    speed_ = SpeedProfile(o.duration_s - o.static_start_s - o.static_end_s, o.accel_time_s,
                          o.speed_min_mps, o.speed_max_mps, o.speed_period_s);
  }
}

void PathTrajectory::validate(const PathTrajectoryOptions& o, size_t waypoint_count) {
  if (!(o.duration_s > 0.0)) invalid("duration_s", "must be positive");
  if (o.static_start_s < 0.0) invalid("static_start_s", "must not be negative");
  if (o.static_end_s < 0.0) invalid("static_end_s", "must not be negative");
  if (o.style == MotionStyle::stationary) return;
  if (waypoint_count < 2) invalid("waypoints", "at least 2 waypoints are needed");
  if (o.loop && waypoint_count < 3) invalid("waypoints", "a loop needs at least 3 waypoints");
  if (!(o.corner_blend_m > 0.0)) invalid("corner_blend_m", "must be positive");
  if (!(o.turnaround_m > 0.0)) invalid("turnaround_m", "must be positive");
  if (!(o.accel_time_s > 0.0)) invalid("accel_time_s", "must be positive");
  if (!(o.speed_period_s > 0.0)) invalid("speed_period_s", "must be positive");
  if (o.speed_min_mps < 0.0 || !(o.speed_max_mps >= o.speed_min_mps) || o.speed_max_mps <= 0.0)
    invalid("speed_max_mps", "need 0 <= speed_min_mps <= speed_max_mps, speed_max_mps > 0");
  if (!(o.gravity_mps2 > 0.0)) invalid("gravity_mps2", "must be positive");
  if (o.duration_s - o.static_start_s - o.static_end_s <= 0.0)
    invalid("duration_s", "leaves no time to move after static_start_s and static_end_s");
}

void PathTrajectory::back_and_forth(const std::vector<Eigen::Vector3d>& points) {
  // The polyline forward, a turn-around, the polyline reversed, a turn-around, as one closed
  // path. Each end is first extended by e along its leg, so that the first and last waypoints
  // lie on straight parts (the rounding there is capped at e), and the turn-around starts there.
  const auto& o = options_;
  const double inf = std::numeric_limits<double>::infinity();
  const size_t n = points.size();
  const Eigen::Vector3d d0 = (points[1] - points[0]).normalized();
  const Eigen::Vector3d d1 = (points[n - 1] - points[n - 2]).normalized();
  const double cap = std::min(o.corner_blend_m, kLegShare * o.turnaround_m);
  const double e0 = std::min(cap, 0.5 * (points[1] - points[0]).norm());
  const double e1 = std::min(cap, 0.5 * (points[n - 1] - points[n - 2]).norm());
  const Eigen::Vector3d first = points[0] - e0 * d0;
  const Eigen::Vector3d last = points[n - 1] + e1 * d1;
  const auto far_turn = turnaround(last, d1, o.turnaround_m);
  const auto near_turn = turnaround(first, -d0, o.turnaround_m);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<double> caps;
  auto add = [&](const Eigen::Vector3d& vertex, double vertex_cap) {
    vertices.push_back(vertex);
    caps.push_back(vertex_cap);
  };
  add(first, e0);
  for (size_t i = 1; i + 1 < n; ++i) add(points[i], inf);
  add(last, e1);
  add(far_turn[0], inf);
  add(far_turn[1], inf);
  add(last, e1);
  for (size_t i = n - 2; i >= 1; --i) add(points[i], inf);
  add(first, e0);
  add(near_turn[0], inf);
  add(near_turn[1], inf);
  path_ = SmoothPath(vertices, caps, o.corner_blend_m);
  start_sigma_ = path_.leg_start(0) + e0 - path_.blend_distance(0);
}

PathTrajectory::Angles PathTrajectory::attitude(const PathMotion& m, const PathPoint& g,
                                                const KinematicState& x,
                                                const Eigen::Vector3d& jerk, double tau) const {
  const Eigen::Vector3d& T = g.tangent;
  const Eigen::Vector3d& K = g.curvature;
  // Heading of the tangent and its rate; well defined at rest (the heading is held).
  const double h2 = T.x() * T.x() + T.y() * T.y();
  const double hn = std::sqrt(h2);
  const double yaw = std::atan2(T.y(), T.x());
  const double kappa_h = (T.x() * K.y() - T.y() * K.x()) / h2;  // d(yaw)/ds
  const double yaw_rate = kappa_h * m.v;
  // Climb angle of the tangent and its rate (|T| = 1).
  const double climb = std::atan2(T.z(), hn);
  const double climb_rate = (K.z() * hn - T.z() * (T.x() * K.x() + T.y() * K.y()) / hn) * m.v;

  Angles out;
  switch (options_.style) {
    case MotionStyle::handheld: {
      const auto& hh = options_.handheld;
      // Sway terms A e(tau) sin(w tau + phase), faded in and out with the speed envelope.
      auto sway = [&](double amplitude, double w, double phase, double& value, double& rate) {
        const double sn = std::sin(w * tau + phase), cs = std::cos(w * tau + phase);
        value = amplitude * m.e * sn;
        rate = amplitude * (m.de * sn + m.e * w * cs);
      };
      const double step_w = 2 * kPi * hh.step_frequency_hz;
      double yaw_sway = 0.0, yaw_sway_rate = 0.0;
      sway(hh.roll_deg * kDeg, 0.5 * step_w, 0.3, out.value.x(), out.rate.x());
      sway(hh.pitch_deg * kDeg, step_w, 1.1, out.value.y(), out.rate.y());
      sway(hh.yaw_deg * kDeg, 2 * kPi * hh.yaw_frequency_hz, 0.7, yaw_sway, yaw_sway_rate);
      out.value.z() = yaw + yaw_sway;
      out.rate.z() = yaw_rate + yaw_sway_rate;
      break;
    }
    case MotionStyle::vehicle:
      // On the road surface: pitch follows the grade, no roll.
      out.value = {0.0, -climb, yaw};
      out.rate = {0.0, -climb_rate, yaw_rate};
      break;
    case MotionStyle::fixed_wing: {
      // Nose along the velocity; bank so that the specific force has no component along the
      // wings (coordinated flight). With f = a - g_W in the heading frame (h forward, n left,
      // z up): f . y_body = sin(roll) (sin(pitch) f_h + cos(pitch) f_z) + cos(roll) f_n = 0.
      // In a level turn this is roll = atan(-v yaw_rate / g): right turns bank right.
      const double pitch = -climb, pitch_rate = -climb_rate;
      const Eigen::Vector3d f = x.a + Eigen::Vector3d(0, 0, options_.gravity_mps2);
      const Eigen::Vector3d h(std::cos(yaw), std::sin(yaw), 0.0), n(-h.y(), h.x(), 0.0);
      const double fh = f.dot(h), fn = f.dot(n), fz = f.z();
      const double dfh = jerk.dot(h) + yaw_rate * fn;
      const double dfn = jerk.dot(n) - yaw_rate * fh;
      const double dfz = jerk.z();
      const double sp = std::sin(pitch), cp = std::cos(pitch);
      const double num = -fn, dnum = -dfn;
      const double den = sp * fh + cp * fz;
      const double dden = pitch_rate * (cp * fh - sp * fz) + sp * dfh + cp * dfz;
      out.value = {std::atan2(num, den), pitch, yaw};
      out.rate = {(den * dnum - num * dden) / (num * num + den * den), pitch_rate, yaw_rate};
      break;
    }
    case MotionStyle::stationary:
      out.value = {0.0, 0.0, yaw};
      break;
  }
  return out;
}

KinematicState PathTrajectory::at(double t) const {
  KinematicState x;
  x.t = t;
  const auto& o = options_;
  const double tau = std::clamp(t, 0.0, o.duration_s) - o.static_start_s;
  const bool moving = o.style != MotionStyle::stationary;
  if (!has_path_) {
    x.p = rest_point_;
    return x;
  }
  const PathMotion m = moving ? speed_.at(tau) : PathMotion{};
  const PathPoint g = path_.at(start_sigma_ + m.s);
  x.p = g.p;
  x.v = g.tangent * m.v;
  x.a = g.curvature * (m.v * m.v) + g.tangent * m.dv;
  const Eigen::Vector3d jerk =
      g.curvature_rate * (m.v * m.v * m.v) + g.curvature * (3.0 * m.v * m.dv) + g.tangent * m.ddv;
  const double tau_c = std::clamp(tau, 0.0, speed_.motion_time());
  if (o.style == MotionStyle::handheld) {
    const double w = 2 * kPi * o.handheld.step_frequency_hz, b = o.handheld.bob_m;
    const double sn = std::sin(w * tau_c), cs = std::cos(w * tau_c);
    x.p.z() += b * m.e * sn;
    x.v.z() += b * (m.de * sn + m.e * w * cs);
    x.a.z() += b * (m.dde * sn + 2.0 * m.de * w * cs - m.e * w * w * sn);
  }
  const Angles angles = attitude(m, g, x, jerk, tau_c);
  const double cr = std::cos(angles.value.x()), sr = std::sin(angles.value.x());
  const double cp = std::cos(angles.value.y()), sp = std::sin(angles.value.y());
  const double cy = std::cos(angles.value.z()), sy = std::sin(angles.value.z());
  // Rz(yaw) Ry(pitch) Rx(roll).
  x.R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,     //
      -sp, cp * sr, cp * cr;
  // omega_body = roll' e_x + Rx^T pitch' e_y + Rx^T Ry^T yaw' e_z.
  const Eigen::Vector3d& d = angles.rate;
  x.omega << d.x() - sp * d.z(), cr * d.y() + sr * cp * d.z(), -sr * d.y() + cr * cp * d.z();
  return x;
}

std::unique_ptr<PathTrajectory> make_path_trajectory(const PathTrajectoryOptions& options) {
  return std::make_unique<PathTrajectory>(options);
}

}  // namespace livgo::sim
