#include "core/rtklib/broadcast_orbit.hpp"

#include <Eigen/Core>
#include <cmath>

#include "core/rtklib/rtklib_internal.hpp"

// Every expression below keeps the operand order of RTKLIB b34's ephemeris.c. The velocity is
// a 1 ms difference of two positions, so one rounding step of difference in a 26 000 km
// position (4 nm) would already show as 4 um/s: matching RTKLIB means matching its rounding,
// not just its algebra. Time arithmetic goes through RTKLIB's own timediff/timeadd (they do
// not trace) for the same reason.

namespace livgo::rtk {

namespace {

// ephemeris.c's own constants (not in rtklib.h); OMGE and CLIGHT come from rtklib.h.
constexpr double kMuGps = 3.9860050e14;    // IS-GPS-200, also QZSS and IRNSS
constexpr double kMuGal = 3.986004418e14;  // Galileo OS SIS ICD
constexpr double kMuBds = 3.986004418e14;  // BeiDou B1I ICD
constexpr double kMuGlo = 3.9860044e14;    // GLONASS ICD (PZ-90)
constexpr double kOmegaEarthGal = 7.2921151467e-5;
constexpr double kOmegaEarthBds = 7.292115e-5;
constexpr double kOmegaEarthGlo = 7.292115e-5;
constexpr double kJ2Glo = 1.0826257e-3;
constexpr double kEarthRadiusGlo = 6378136.0;
constexpr double kSinMinus5Deg = -0.0871557427476582;  // BeiDou GEO frame tilt
constexpr double kCosMinus5Deg = 0.9961946980917456;
constexpr double kKeplerTolerance = 1e-13;  // on the eccentric anomaly, rad
constexpr int kKeplerMaxIterations = 30;
constexpr double kGlonassStep = 60.0;        // RK4 step, s
constexpr double kGlonassOrbitError = 5.0;   // m
constexpr double kGalileoNapaError = 500.0;  // SISA "no accuracy prediction available", m
constexpr double kDifferenceStep = 1e-3;     // ephpos' step for velocity and drift, s

double square(double x) { return x * x; }

// One evaluation of a record at one instant: what eph2pos / geph2pos return.
struct Evaluation {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double clock_s = 0.0;
  double variance_m2 = 0.0;
};

// ---- selection (seleph / selgeph with iode = -1) ----

// Largest |toe - teph| seleph accepts. b34 adds a second of slack to every system but Galileo.
double max_toe_distance(int sys) {
  switch (sys) {
    case SYS_GAL:
      return MAXDTOE_GAL;
    case SYS_QZS:
      return MAXDTOE_QZS + 1.0;
    case SYS_CMP:
      return MAXDTOE_CMP + 1.0;
    case SYS_IRN:
      return MAXDTOE_IRN + 1.0;
    default:
      return MAXDTOE + 1.0;
  }
}

// b34 keeps only the Galileo message type RTKLIB is set to (I/NAV unless someone called
// setseleph), and never a record whose age of data is <= 0: its clock and orbit were not yet
// being broadcast at teph.
bool galileo_record_usable(const eph_t& eph, gtime_t teph, int selection) {
  if (selection == 0 && !(eph.code & (1 << 9))) return false;  // I/NAV wanted
  if (selection == 1 && !(eph.code & (1 << 8))) return false;  // F/NAV wanted
  return timediff(eph.toe, teph) < 0.0;
}

// Caller holds the lock (getseleph reads RTKLIB's global selection).
const eph_t* select_ephemeris(const nav_t& nav, int number, int sys, gtime_t teph) {
  const double tmax = max_toe_distance(sys);
  const int galileo_selection = sys == SYS_GAL ? getseleph(SYS_GAL) : 0;
  double tmin = tmax + 1.0;
  const eph_t* best = nullptr;
  for (int i = 0; i < nav.n; ++i) {
    const eph_t& eph = nav.eph[i];
    if (eph.sat != number) continue;
    if (sys == SYS_GAL && !galileo_record_usable(eph, teph, galileo_selection)) continue;
    const double t = std::fabs(timediff(eph.toe, teph));
    if (t > tmax) continue;
    if (t <= tmin) {  // "<=": of equally close records the later one wins
      best = &eph;
      tmin = t;
    }
  }
  return best;
}

const geph_t* select_glonass_ephemeris(const nav_t& nav, int number, gtime_t teph) {
  const double tmax = MAXDTOE_GLO;
  double tmin = tmax + 1.0;
  const geph_t* best = nullptr;
  for (int i = 0; i < nav.ng; ++i) {
    const geph_t& geph = nav.geph[i];
    if (geph.sat != number) continue;
    const double t = std::fabs(timediff(geph.toe, teph));
    if (t > tmax) continue;
    if (t <= tmin) {
      best = &geph;
      tmin = t;
    }
  }
  return best;
}

// ---- Keplerian records (eph2pos) ----

struct KeplerConstants {
  double mu;
  double earth_rotation;
};

KeplerConstants kepler_constants(int sys) {
  switch (sys) {
    case SYS_GAL:
      return {kMuGal, kOmegaEarthGal};
    case SYS_CMP:
      return {kMuBds, kOmegaEarthBds};
    default:
      return {kMuGps, OMGE};
  }
}

// b34 (ICD B1I 3.0 table 4-1) treats C01-C05 and C59-C63 as GEO; eph.flag is not consulted.
bool is_beidou_geo(int sys, int prn) { return sys == SYS_CMP && (prn <= 5 || prn >= 59); }

// URA / SISA index to variance, m^2 (var_uraeph).
double ura_variance(int sys, int ura) {
  static const double kUraValue[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                     96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  if (sys == SYS_GAL) {  // SISA, Galileo OS SIS ICD 5.1.11
    if (ura <= 49) return square(ura * 0.01);
    if (ura <= 74) return square(0.5 + (ura - 50) * 0.02);
    if (ura <= 99) return square(1.0 + (ura - 75) * 0.04);
    if (ura <= 125) return square(2.0 + (ura - 100) * 0.16);
    return square(kGalileoNapaError);
  }
  return ura < 0 || 14 < ura ? square(6144.0) : square(kUraValue[ura]);
}

// Eccentric anomaly from the mean anomaly by Newton's method; nullopt when it has not
// converged in kKeplerMaxIterations (RTKLIB then leaves its outputs unset).
std::optional<double> eccentric_anomaly(double mean_anomaly, double e) {
  double ea = mean_anomaly, previous = 0.0;
  int n = 0;
  for (; std::fabs(ea - previous) > kKeplerTolerance && n < kKeplerMaxIterations; ++n) {
    previous = ea;
    ea -= (ea - e * std::sin(ea) - mean_anomaly) / (1.0 - e * std::cos(ea));
  }
  if (n >= kKeplerMaxIterations) return std::nullopt;
  return ea;
}

// Position in the orbital plane after the harmonic corrections, and the corrected inclination.
struct OrbitalPlane {
  double x, y;  // m
  double inclination;
};

OrbitalPlane orbital_plane(const eph_t& eph, double tk, double sin_e, double cos_e) {
  double u = std::atan2(std::sqrt(1.0 - eph.e * eph.e) * sin_e, cos_e - eph.e) + eph.omg;
  double r = eph.A * (1.0 - eph.e * cos_e);
  double i = eph.i0 + eph.idot * tk;
  const double sin2u = std::sin(2.0 * u), cos2u = std::cos(2.0 * u);
  u += eph.cus * sin2u + eph.cuc * cos2u;
  r += eph.crs * sin2u + eph.crc * cos2u;
  i += eph.cis * sin2u + eph.cic * cos2u;
  return {r * std::cos(u), r * std::sin(u), i};
}

// Orbital plane to ECEF. The node longitude runs with the earth's rotation for MEO/IGSO;
// a BeiDou GEO's is computed in an inertial-like frame, tilted by -5 deg about x and turned
// by the earth rotation since toe, as the BeiDou ICD prescribes.
Eigen::Vector3d plane_to_ecef(const eph_t& eph, const OrbitalPlane& p, double tk,
                              double earth_rotation, bool geo) {
  const double cosi = std::cos(p.inclination);
  if (geo) {
    const double node = eph.OMG0 + eph.OMGd * tk - earth_rotation * eph.toes;
    const double sin_node = std::sin(node), cos_node = std::cos(node);
    const double xg = p.x * cos_node - p.y * cosi * sin_node;
    const double yg = p.x * sin_node + p.y * cosi * cos_node;
    const double zg = p.y * std::sin(p.inclination);
    const double sino = std::sin(earth_rotation * tk), coso = std::cos(earth_rotation * tk);
    return {xg * coso + yg * sino * kCosMinus5Deg + zg * sino * kSinMinus5Deg,
            -xg * sino + yg * coso * kCosMinus5Deg + zg * coso * kSinMinus5Deg,
            -yg * kSinMinus5Deg + zg * kCosMinus5Deg};
  }
  const double node = eph.OMG0 + (eph.OMGd - earth_rotation) * tk - earth_rotation * eph.toes;
  const double sin_node = std::sin(node), cos_node = std::cos(node);
  return {p.x * cos_node - p.y * cosi * sin_node, p.x * sin_node + p.y * cosi * cos_node,
          p.y * std::sin(p.inclination)};
}

std::optional<Evaluation> kepler_evaluation(const eph_t& eph, int sys, int prn, gtime_t time) {
  Evaluation out;
  if (eph.A <= 0.0) return out;  // RTKLIB: zero position, clock and variance
  const double tk = timediff(time, eph.toe);
  const KeplerConstants k = kepler_constants(sys);
  const double mean_anomaly = eph.M0 + (std::sqrt(k.mu / (eph.A * eph.A * eph.A)) + eph.deln) * tk;
  const std::optional<double> ea = eccentric_anomaly(mean_anomaly, eph.e);
  if (!ea) return std::nullopt;
  const double sin_e = std::sin(*ea), cos_e = std::cos(*ea);
  out.position = plane_to_ecef(eph, orbital_plane(eph, tk, sin_e, cos_e), tk, k.earth_rotation,
                               is_beidou_geo(sys, prn));
  // Clock polynomial about toc (no group delay), then the relativistic eccentricity term.
  const double tc = timediff(time, eph.toc);
  out.clock_s = eph.f0 + eph.f1 * tc + eph.f2 * tc * tc;
  out.clock_s -= 2.0 * std::sqrt(k.mu * eph.A) * eph.e * sin_e / (CLIGHT * CLIGHT);
  out.variance_m2 = ura_variance(sys, eph.sva);
  return out;
}

// ---- GLONASS records (geph2pos) ----

// Position and velocity, PZ-90 (taken as ECEF), m and m/s.
using GlonassState = Eigen::Matrix<double, 6, 1>;

// Equations of motion in the rotating frame: central force, J2, centrifugal and Coriolis
// terms, plus the broadcast luni-solar acceleration (GLONASS ICD A.3.1.2, with RTKLIB's fix
// of the Coriolis signs).
GlonassState glonass_derivative(const GlonassState& x, const double* acceleration) {
  GlonassState xdot = GlonassState::Zero();
  // RTKLIB's dot() sums from the last component to the first.
  const double r2 = x[2] * x[2] + x[1] * x[1] + x[0] * x[0];
  if (r2 <= 0.0) return xdot;
  const double r3 = r2 * std::sqrt(r2);
  const double omg2 = square(kOmegaEarthGlo);
  const double a = 1.5 * kJ2Glo * kMuGlo * square(kEarthRadiusGlo) / r2 / r3;
  const double b = 5.0 * x[2] * x[2] / r2;
  const double c = -kMuGlo / r3 - a * (1.0 - b);
  xdot[0] = x[3];
  xdot[1] = x[4];
  xdot[2] = x[5];
  xdot[3] = (c + omg2) * x[0] + 2.0 * kOmegaEarthGlo * x[4] + acceleration[0];
  xdot[4] = (c + omg2) * x[1] - 2.0 * kOmegaEarthGlo * x[3] + acceleration[1];
  xdot[5] = (c - 2.0 * a) * x[2] + acceleration[2];
  return xdot;
}

// One classical Runge-Kutta step of h seconds (glorbit). Written per coefficient so each
// sum is formed in RTKLIB's order.
void glonass_rk4_step(double h, const double* acceleration, GlonassState& x) {
  GlonassState w;
  const GlonassState k1 = glonass_derivative(x, acceleration);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k1[i] * h / 2.0;
  const GlonassState k2 = glonass_derivative(w, acceleration);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k2[i] * h / 2.0;
  const GlonassState k3 = glonass_derivative(w, acceleration);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k3[i] * h;
  const GlonassState k4 = glonass_derivative(w, acceleration);
  for (int i = 0; i < 6; ++i) x[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * h / 6.0;
}

Evaluation glonass_evaluation(const geph_t& geph, gtime_t time) {
  double t = timediff(time, geph.toe);
  Evaluation out;
  out.clock_s = -geph.taun + geph.gamn * t;
  GlonassState x;
  x << geph.pos[0], geph.pos[1], geph.pos[2], geph.vel[0], geph.vel[1], geph.vel[2];
  // Whole steps of 60 s from toe towards t, then the remainder (RTKLIB stops at 1 ns).
  for (double step = t < 0.0 ? -kGlonassStep : kGlonassStep; std::fabs(t) > 1e-9; t -= step) {
    if (std::fabs(t) < kGlonassStep) step = t;
    glonass_rk4_step(step, geph.acc, x);
  }
  out.position = x.head<3>();
  out.variance_m2 = square(kGlonassOrbitError);
  return out;
}

// ---- ephpos ----

// The state from evaluations at t and t + 1 ms, as ephpos forms it.
SatelliteState state_from(SatelliteId sat, const Evaluation& at, const Evaluation& later,
                          int health) {
  SatelliteState state;
  state.sat = sat;
  state.position_ecef = at.position;
  state.velocity_ecef = (later.position - at.position) / kDifferenceStep;
  state.clock_bias_s = at.clock_s;
  state.clock_drift_sps = (later.clock_s - at.clock_s) / kDifferenceStep;
  state.variance_m2 = later.variance_m2;  // ephpos keeps the second call's (the same value)
  state.health_flags = health;
  return state;
}

bool is_kepler_system(int sys) {
  return sys == SYS_GPS || sys == SYS_GAL || sys == SYS_QZS || sys == SYS_CMP || sys == SYS_IRN;
}

}  // namespace

std::optional<SatelliteState> broadcast_satellite_state(const Navigation& navigation,
                                                        SatelliteId sat, Time transmit_time,
                                                        Time ephemeris_time) {
  if (sat.system == GnssSystem::sbas) return std::nullopt;
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  const int number = satellite_number_locked(sat);
  if (number <= 0) return std::nullopt;
  int prn = 0;
  const int sys = satsys(number, &prn);
  const nav_t& nav = navigation.impl().nav;
  const gtime_t time = to_rtklib(transmit_time);
  const gtime_t later = timeadd(time, kDifferenceStep);
  const gtime_t teph = to_rtklib(ephemeris_time);

  if (sys == SYS_GLO) {
    const geph_t* geph = select_glonass_ephemeris(nav, number, teph);
    if (!geph) return std::nullopt;
    return state_from(sat, glonass_evaluation(*geph, time), glonass_evaluation(*geph, later),
                      geph->svh);
  }
  if (!is_kepler_system(sys)) return std::nullopt;
  const eph_t* eph = select_ephemeris(nav, number, sys, teph);
  if (!eph) return std::nullopt;
  const std::optional<Evaluation> at = kepler_evaluation(*eph, sys, prn, time);
  const std::optional<Evaluation> after = kepler_evaluation(*eph, sys, prn, later);
  if (!at || !after) return std::nullopt;
  return state_from(sat, *at, *after, eph->svh);
}

}  // namespace livgo::rtk
