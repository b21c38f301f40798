#include "sim/gnss_constellation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/error.hpp"
#include "core/rtklib/navigation.hpp"

namespace livgo::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Constants of RTKLIB's eph2pos / geph2pos per system: the orbits must be generated with the
// values RTKLIB evaluates them with.
constexpr double kMuGps = 3.9860050e14;
constexpr double kMuGalBds = 3.986004418e14;
constexpr double kOmegaEarthGpsGal = 7.2921151467e-5;
constexpr double kOmegaEarthBds = 7.292115e-5;
constexpr double kMuGlo = 3.9860044e14;
constexpr double kJ2Glo = 1.0826257e-3;
constexpr double kReGlo = 6378136.0;
constexpr double kOmegaEarthGlo = 7.292115e-5;

// GLONASS frequency channels of slots 1-24 (antipodal satellites of a plane share one).
constexpr int kGlonassChannels[24] = {1,  -4, 5, 6,  1, -4, 5, 6, -2, -7, 0, -1,
                                      -2, -7, 0, -1, 4, -3, 3, 2, 4,  -3, 3, 2};

struct Design {
  GnssSystem system;
  int planes;
  int per_plane;
  double semi_major_axis_m;
  double inclination_deg;
  double phasing_deg;  // argument of latitude offset between adjacent planes
  std::vector<int> prns;
  double toe_interval_s;
  double eccentricity_max = 0.01;  // drawn in [0.001, max]
};

Design design_of(GnssSystem system) {
  switch (system) {
    case GnssSystem::gps: {
      std::vector<int> prns;
      for (int p = 1; p <= 30; ++p) prns.push_back(p);
      return {system, 6, 5, 26559.7e3, 55.0, 12.0, prns, 7200.0};
    }
    case GnssSystem::galileo:
      return {
          system,
          3,
          8,
          29599.8e3,
          56.0,
          15.0,
          {2, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13, 15, 19, 21, 24, 25, 26, 27, 29, 30, 31, 33, 34, 36},
          600.0};
    case GnssSystem::beidou:
      return {system,
              3,
              8,
              27906.1e3,
              55.0,
              15.0,
              {19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,
               32, 33, 34, 35, 36, 37, 41, 42, 43, 44, 45, 46},
              3600.0};
    case GnssSystem::glonass: {
      std::vector<int> prns;
      for (int p = 1; p <= 24; ++p) prns.push_back(p);
      return {system, 3, 8, 25508.0e3, 64.8, 15.0, prns, 1800.0, 0.002};  // near-circular
    }
    default:
      throw Error("gnss constellation: system not simulated");
  }
}

double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double q(double v) { return rtk::rinex_nav_value(v); }

// Orbital elements of one satellite at the reference epoch; node longitude in ECEF.
struct Elements {
  double a = 0.0, e = 0.0, i = 0.0, node_ecef = 0.0, omega = 0.0, mean_anomaly = 0.0;
};

// Per-satellite draws, in a fixed order so a seed always gives the same constellation.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  double signed_magnitude(double lo, double hi) {
    const double m = uniform(lo, hi);
    return uniform(0.0, 1.0) < 0.5 ? -m : m;
  }

 private:
  std::mt19937_64 rng_;
};

std::uint64_t mix_seed(long long seed, GnssSystem system, int prn) {
  // splitmix64 of (seed, system, prn): independent streams per satellite.
  std::uint64_t z = static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ULL +
                    (static_cast<std::uint64_t>(system) << 8) + static_cast<std::uint64_t>(prn);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

Elements draw_elements(const Design& d, int plane, int slot, Draws& r) {
  Elements el;
  el.a = d.semi_major_axis_m * (1.0 + r.uniform(-2e-5, 2e-5));
  el.e = r.uniform(0.001, d.eccentricity_max);
  el.i = (d.inclination_deg + r.uniform(-0.5, 0.5)) * kDeg;
  el.node_ecef = wrap_pi((plane * 360.0 / d.planes + r.uniform(-1.0, 1.0)) * kDeg);
  el.omega = wrap_pi(r.uniform(-kPi, kPi));
  const double u =
      (slot * 360.0 / d.per_plane + plane * d.phasing_deg + r.uniform(-2.0, 2.0)) * kDeg;
  el.mean_anomaly = wrap_pi(u - el.omega);  // e is small: M ~ true anomaly
  return el;
}

// toe grid points t0 + k*interval (k integer, offset `phase` seconds) covering [from, to].
std::vector<Time> grid(Time from, Time to, double interval_s, double phase_s) {
  const auto interval_ns = static_cast<std::int64_t>(interval_s * 1e9);
  const auto phase_ns = static_cast<std::int64_t>(std::llround(phase_s * 1e9));
  auto floor_div = [](std::int64_t a, std::int64_t b) {
    return a / b - ((a % b != 0) && ((a < 0) != (b < 0)));
  };
  std::vector<Time> out;
  for (std::int64_t k = floor_div(from.ns() - phase_ns, interval_ns);; ++k) {
    const Time t = Time::from_ns(k * interval_ns + phase_ns);
    out.push_back(t);
    if (t >= to) break;
  }
  return out;
}

// ---- Keplerian systems ----

void add_kepler_satellite(const Design& d, int plane, int slot, int prn, Time t_ref, Time from,
                          Time to, long long seed, std::vector<rtk::KeplerEphemeris>& out) {
  Draws r(mix_seed(seed, d.system, prn));
  const Elements el = draw_elements(d, plane, slot, r);
  const bool bds = d.system == GnssSystem::beidou;
  const bool gal = d.system == GnssSystem::galileo;
  const double mu = d.system == GnssSystem::gps ? kMuGps : kMuGalBds;
  const double omega_e = bds ? kOmegaEarthBds : kOmegaEarthGpsGal;

  const double sqrt_a = q(std::sqrt(el.a));
  const double a = sqrt_a * sqrt_a;
  const double e = q(el.e);
  const double omega = q(el.omega);
  const double delta_n = q(r.uniform(3.5e-9, 5.5e-9));
  const double omg_dot = q(r.uniform(-8.8e-9, -7.8e-9) * (gal ? 0.7 : 1.0));
  const double i_dot = q(r.uniform(-5e-10, 5e-10));
  const double cuc = q(r.uniform(-5e-6, 5e-6)), cus = q(r.uniform(-5e-6, 5e-6));
  const double crc = q(r.uniform(100.0, 320.0)), crs = q(r.uniform(-120.0, 120.0));
  const double cic = q(r.uniform(-2e-7, 2e-7)), cis = q(r.uniform(-2e-7, 2e-7));
  const double af0_ref = r.signed_magnitude(1e-5, 1e-4);
  const double af1 = q(r.uniform(-2e-12, 2e-12));
  const double tgd0 = q(r.uniform(-5e-9, 5e-9));
  const double tgd1 = q(gal ? tgd0 + r.uniform(-5e-10, 5e-10) : r.uniform(-5e-9, 5e-9));
  const int iode_base = r.integer(0, 200);
  const double n = std::sqrt(mu / (a * a * a)) + delta_n;

  // BeiDou toe on whole BDT hours (BDT = GPST - 14 s); Galileo's strictly before each epoch
  // (RTKLIB uses a Galileo record only once its toe has passed).
  const double phase = bds ? 14.0 : 0.0;
  const Time first = gal ? from.add_seconds(-d.toe_interval_s) : from;
  int k = 0;
  for (const Time toe : grid(first, to, d.toe_interval_s, phase)) {
    const double tk = diff_seconds(toe, t_ref);
    const double toes = rtk::ephemeris_week_tow(d.system, toe).tow;
    rtk::KeplerEphemeris eph;
    eph.sat = SatelliteId{d.system, static_cast<std::uint8_t>(prn)};
    eph.toe = toe;
    eph.toc = toe;
    eph.ttr = d.system == GnssSystem::gps ? toe.add_seconds(-7200.0) : toe;
    const auto wt = rtk::ephemeris_week_tow(d.system, toe);
    eph.week = wt.week;
    eph.toe_tow = wt.tow;
    eph.iode = gal ? (iode_base + k) % 1024 : (iode_base + k) % 256;
    eph.iodc = gal ? 0 : eph.iode;
    eph.health = 0;
    // GPS: C/A and P on L2; Galileo: I/NAV E1-B + E5b-I, clock for E5b/E1 (what RTKLIB's
    // default Galileo selection requires); BeiDou: spare.
    eph.code = d.system == GnssSystem::gps ? 1 : gal ? 517 : 0;
    // URA 2.0 m (GPS/BDS index 0); Galileo SISA index 100 (2.0 m): the largest index that
    // survives RTKLIB's RINEX writer/reader (sisa_index truncates values above 2 m wrongly).
    eph.ura = gal ? 100 : 0;
    eph.A = a;
    eph.e = e;
    eph.i0 = q(el.i + i_dot * tk);
    eph.OMG0 = q(wrap_pi(el.node_ecef + (omg_dot - omega_e) * tk + omega_e * toes));
    eph.omg = omega;
    eph.M0 = q(wrap_pi(el.mean_anomaly + n * tk));
    eph.delta_n = delta_n;
    eph.OMG_dot = omg_dot;
    eph.i_dot = i_dot;
    eph.cuc = cuc;
    eph.cus = cus;
    eph.crc = crc;
    eph.crs = crs;
    eph.cic = cic;
    eph.cis = cis;
    eph.af0 = q(af0_ref + af1 * tk);
    eph.af1 = af1;
    eph.af2 = 0.0;
    eph.tgd0 = tgd0;
    eph.tgd1 = gal || bds ? tgd1 : 0.0;
    eph.fit_hours = d.system == GnssSystem::gps ? 4.0 : 0.0;
    out.push_back(eph);
    ++k;
  }
}

// ---- GLONASS ----

using State6 = Eigen::Matrix<double, 6, 1>;

// RTKLIB's deq (PZ-90 J2 model in the rotating frame), luni-solar acceleration 0.
State6 glonass_derivative(const State6& x) {
  const double r2 = x.head<3>().squaredNorm();
  const double r3 = r2 * std::sqrt(r2);
  const double omg2 = kOmegaEarthGlo * kOmegaEarthGlo;
  const double a = 1.5 * kJ2Glo * kMuGlo * kReGlo * kReGlo / r2 / r3;
  const double b = 5.0 * x[2] * x[2] / r2;
  const double c = -kMuGlo / r3 - a * (1.0 - b);
  State6 d;
  d << x[3], x[4], x[5], (c + omg2) * x[0] + 2.0 * kOmegaEarthGlo * x[4],
      (c + omg2) * x[1] - 2.0 * kOmegaEarthGlo * x[3], (c - 2.0 * a) * x[2];
  return d;
}

State6 integrate_glonass(State6 x, double dt) {
  constexpr double kStep = 10.0;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::fabs(dt) / kStep)));
  const double h = dt / steps;
  for (int i = 0; i < steps; ++i) {
    const State6 k1 = glonass_derivative(x);
    const State6 k2 = glonass_derivative(x + 0.5 * h * k1);
    const State6 k3 = glonass_derivative(x + 0.5 * h * k2);
    const State6 k4 = glonass_derivative(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

// Keplerian position/velocity at t in ECEF; the inertial frame is ECEF at t_ref.
State6 kepler_state_ecef(const Elements& el, double mu, double dt_from_ref) {
  const double n = std::sqrt(mu / (el.a * el.a * el.a));
  const double m = el.mean_anomaly + n * dt_from_ref;
  double ea = m;
  for (int i = 0; i < 30; ++i) ea -= (ea - el.e * std::sin(ea) - m) / (1.0 - el.e * std::cos(ea));
  const double cos_e = std::cos(ea), sin_e = std::sin(ea);
  const double sq = std::sqrt(1.0 - el.e * el.e);
  const Eigen::Vector3d p_orb(el.a * (cos_e - el.e), el.a * sq * sin_e, 0.0);
  const double edot = n / (1.0 - el.e * cos_e);
  const Eigen::Vector3d v_orb(-el.a * sin_e * edot, el.a * sq * cos_e * edot, 0.0);
  const Eigen::Matrix3d r_inertial = (Eigen::AngleAxisd(el.node_ecef, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(el.i, Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(el.omega, Eigen::Vector3d::UnitZ()))
                                         .toRotationMatrix();
  const Eigen::Matrix3d to_ecef =
      Eigen::AngleAxisd(-kOmegaEarthGlo * dt_from_ref, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p = to_ecef * r_inertial * p_orb;
  const Eigen::Vector3d w(0.0, 0.0, kOmegaEarthGlo);
  const Eigen::Vector3d v = to_ecef * r_inertial * v_orb - w.cross(p);
  State6 x;
  x << p, v;
  return x;
}

void add_glonass_satellite(const Design& d, int plane, int slot, int prn, Time t_ref, Time from,
                           Time to, long long seed, std::vector<rtk::GlonassEphemeris>& out) {
  Draws r(mix_seed(seed, d.system, prn));
  const Elements el = draw_elements(d, plane, slot, r);
  const double clock_ref = r.signed_magnitude(1e-5, 1e-4);  // satellite clock at t_ref, s
  const double gamma = q(r.uniform(-2e-12, 2e-12));
  const int leap = t_ref.leap_seconds();

  // toe at hh:15 / hh:45 UTC: in GPST that grid is shifted by the leap seconds.
  const std::vector<Time> toes = grid(from, to, d.toe_interval_s, 900.0 + leap);
  State6 x = kepler_state_ecef(el, kMuGlo, diff_seconds(toes.front(), t_ref));
  Time at = toes.front();
  for (const Time toe : toes) {
    x = integrate_glonass(x, diff_seconds(toe, at));
    at = toe;
    rtk::GlonassEphemeris g;
    g.sat = SatelliteId{GnssSystem::glonass, static_cast<std::uint8_t>(prn)};
    g.toe = toe;
    g.tof = toe.add_seconds(-900.0);
    g.frequency_channel = kGlonassChannels[prn - 1];
    // RINEX readers derive IODE from toe: tb = index of the quarter hour of UTC+3h in the day.
    const double utc_tow = std::fmod(static_cast<double>(toe.to_utc_ns() / Time::kNsPerSecond) -
                                         static_cast<double>(Time::kGpsEpochUnixSeconds),
                                     604800.0);
    g.iode = static_cast<int>(std::fmod(utc_tow + 10800.0, 86400.0) / 900.0 + 0.5);
    g.health = 0;
    g.age = 0;
    g.ura = 0;
    for (int i = 0; i < 3; ++i) {
      g.position[i] = q(x[i] / 1e3) * 1e3;
      g.velocity[i] = q(x[3 + i] / 1e3) * 1e3;
    }
    g.acceleration.setZero();
    // Satellite clock = -tau_n + gamma (t - toe), continuous over records.
    g.tau_n = q(-(clock_ref + gamma * diff_seconds(toe, t_ref)));
    g.gamma = gamma;
    g.delta_tau_n = 0.0;  // not carried by RINEX navigation files
    out.push_back(g);
  }
}

rtk::KlobucharParameters draw_klobuchar(long long seed) {
  // A typical broadcast set, scaled a little per seed.
  Draws r(mix_seed(seed, GnssSystem::gps, 255));
  const double alpha[4] = {1.0245e-8, 1.4901e-8, -5.9605e-8, -1.1921e-7};
  const double beta[4] = {8.8064e4, 4.9152e4, -1.3107e5, -3.2768e5};
  const double scale_a = r.uniform(0.8, 1.2), scale_b = r.uniform(0.9, 1.1);
  rtk::KlobucharParameters k;
  for (int i = 0; i < 4; ++i) {
    k.alpha[i] = rtk::rinex_nav_value(alpha[i] * scale_a, 4);
    k.beta[i] = rtk::rinex_nav_value(beta[i] * scale_b, 4);
  }
  return k;
}

}  // namespace

void GnssConstellationOptions::bind(ConfigSection& s) {
  s.field("systems", systems, "GNSS simulated, RINEX letters (G, R, E, C)");
  s.field("seed", seed, "random seed of the orbits and clocks");
  s.field("epoch", epoch, "scenario start, UTC (YYYY-MM-DDTHH:MM:SSZ)");
  s.field("duration_s", duration_s, "span the ephemerides must cover, s");
}

std::vector<GnssSystem> parse_gnss_systems(const std::vector<std::string>& letters,
                                           const std::string& key) {
  std::vector<GnssSystem> out;
  for (const auto& l : letters) {
    const auto s = l.size() == 1 ? system_from_letter(l[0]) : std::nullopt;
    if (!s || (*s != GnssSystem::gps && *s != GnssSystem::glonass && *s != GnssSystem::galileo &&
               *s != GnssSystem::beidou)) {
      throw Error(key + ": unknown system '" + l + "' (expected G, R, E or C)");
    }
    if (std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
  }
  return out;
}

Time constellation_epoch(const GnssConstellationOptions& options) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0.0;
  char tail[8] = "";
  const int n =
      std::sscanf(options.epoch.c_str(), "%d-%d-%dT%d:%d:%lf%7s", &y, &mo, &d, &h, &mi, &sec, tail);
  if (n < 6 || (n == 7 && std::string(tail) != "Z") || mo < 1 || mo > 12 || d < 1 || d > 31 ||
      h < 0 || h > 23 || mi < 0 || mi > 59 || sec < 0.0 || sec >= 61.0) {
    throw Error("gnss_constellation.epoch: cannot parse '" + options.epoch +
                "' (expected YYYY-MM-DDTHH:MM:SSZ, UTC)");
  }
  return Time::from_utc_calendar(y, mo, d, h, mi, sec);
}

GnssConstellation generate_constellation(const GnssConstellationOptions& options) {
  const auto systems = parse_gnss_systems(options.systems, "gnss_constellation.systems");
  if (!(options.duration_s > 0.0)) throw Error("gnss_constellation.duration_s must be positive");
  const Time start = constellation_epoch(options);
  // A minute of margin on both sides: signals leave the satellites ~0.1 s before the first
  // epoch, and a scenario may overrun by an epoch or two.
  const Time from = start.add_seconds(-60.0);
  const Time to = start.add_seconds(options.duration_s + 60.0);

  GnssConstellation c;
  c.klobuchar = draw_klobuchar(options.seed);
  for (const GnssSystem system : systems) {
    const Design d = design_of(system);
    for (int plane = 0; plane < d.planes; ++plane) {
      for (int slot = 0; slot < d.per_plane; ++slot) {
        const int prn = d.prns[static_cast<size_t>(plane * d.per_plane + slot)];
        if (system == GnssSystem::glonass) {
          add_glonass_satellite(d, plane, slot, prn, start, from, to, options.seed, c.glonass);
        } else {
          add_kepler_satellite(d, plane, slot, prn, start, from, to, options.seed, c.kepler);
        }
      }
    }
  }
  return c;
}

}  // namespace livgo::sim
