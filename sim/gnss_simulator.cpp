#include "sim/gnss_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"
#include "core/rtklib/satellite_states.hpp"
#include "sim/gnss_constellation.hpp"

namespace livgo::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kC = kSpeedOfLight;
// Half-width of the central difference that turns the phase model into Doppler: wide enough
// that rounding (~1e-8 m on 2e7 m) stays below 1e-6 m/s, narrow enough that the truncation
// error (third derivative of the range) is far below that.
constexpr double kDopplerHalfWidthS = 0.01;
constexpr int kAmbiguityRange = 1 << 20;  // cycles
constexpr int kMaxSlipCycles = 20;

std::uint64_t split_mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t stream_seed(long long seed, std::uint64_t stream) {
  return split_mix(split_mix(static_cast<std::uint64_t>(seed)) ^ stream);
}

double clamp_sigma(double min_value, double max_value, double elevation_rad) {
  const double s = std::sin(std::max(elevation_rad, 1e-3));
  return std::clamp(min_value / s, min_value, max_value);
}

void validate(const GnssSimOptions& o) {
  auto fail = [](const std::string& what) { throw Error("gnss: " + what); };
  if (o.rate_hz < 1 || o.rate_hz > 20) fail("rate_hz must be within 1-20");
  if (o.outages.size() % 2 != 0) fail("outages: pairs [start_s, end_s, ...] expected");
  for (size_t i = 0; i + 1 < o.outages.size(); i += 2) {
    if (!(o.outages[i] < o.outages[i + 1])) fail("outages: start must be before end");
  }
  if (o.nlos_injections.size() % 4 != 0) {
    fail("nlos_injections: quadruples [start_s, end_s, extra_path_m, fraction, ...] expected");
  }
  for (size_t i = 0; i + 3 < o.nlos_injections.size(); i += 4) {
    if (!(o.nlos_injections[i] < o.nlos_injections[i + 1])) {
      fail("nlos_injections: start must be before end");
    }
    const double f = o.nlos_injections[i + 3];
    if (!(f > 0.0 && f <= 1.0)) fail("nlos_injections: fraction must be in (0, 1]");
  }
  const std::pair<const char*, double> non_negative[] = {
      {"code_sigma_min_m", o.code_sigma_min_m},
      {"code_sigma_max_m", o.code_sigma_max_m},
      {"phase_sigma_min_m", o.phase_sigma_min_m},
      {"phase_sigma_max_m", o.phase_sigma_max_m},
      {"doppler_sigma_min_hz", o.doppler_sigma_min_hz},
      {"doppler_sigma_max_hz", o.doppler_sigma_max_hz},
      {"cn0_sigma_db", o.cn0_sigma_db},
      {"clock_bias_noise_s_per_sqrt_s", o.clock_bias_noise_s_per_sqrt_s},
      {"clock_drift_noise_sps_per_sqrt_s", o.clock_drift_noise_sps_per_sqrt_s},
      {"clock_jump_rate_per_hour", o.clock_jump_rate_per_hour},
      {"iono_residual_fraction", o.iono_residual_fraction},
      {"tropo_residual_zenith_m", o.tropo_residual_zenith_m},
      {"nlos_extra_path_min_m", o.nlos_extra_path_min_m},
      {"nlos_cn0_penalty_db", o.nlos_cn0_penalty_db},
      {"multipath_code_amplitude_m", o.multipath_code_amplitude_m},
      {"multipath_phase_amplitude_m", o.multipath_phase_amplitude_m},
      {"multipath_max_distance_m", o.multipath_max_distance_m},
      {"cycle_slip_rate_per_hour", o.cycle_slip_rate_per_hour},
  };
  for (const auto& [key, value] : non_negative) {
    if (!(value >= 0.0)) fail(std::string(key) + " must not be negative");
  }
  if (o.code_sigma_min_m > o.code_sigma_max_m) fail("code_sigma_min_m > code_sigma_max_m");
  if (o.phase_sigma_min_m > o.phase_sigma_max_m) fail("phase_sigma_min_m > phase_sigma_max_m");
  if (o.doppler_sigma_min_hz > o.doppler_sigma_max_hz) {
    fail("doppler_sigma_min_hz > doppler_sigma_max_hz");
  }
  if (o.nlos_extra_path_min_m > o.nlos_extra_path_max_m) {
    fail("nlos_extra_path_min_m > nlos_extra_path_max_m");
  }
  if (!(o.multipath_decay_m > 0.0)) fail("multipath_decay_m must be positive");
  if (!(o.clock_jump_threshold_s > 0.0)) fail("clock_jump_threshold_s must be positive");
  if (!(o.elevation_mask_deg >= 0.0 && o.elevation_mask_deg < 90.0)) {
    fail("elevation_mask_deg must be within [0, 90)");
  }
  for (const auto& [key, p] :
       {std::pair<const char*, double>{"nlos_probability", o.nlos_probability},
        {"cycle_slip_flagged_fraction", o.cycle_slip_flagged_fraction}}) {
    if (!(p >= 0.0 && p <= 1.0)) fail(std::string(key) + " must be within [0, 1]");
  }
}

// A smooth, zero-mean, unit-variance function of time: three sinusoids of random period and
// phase. Deterministic in t, so the Doppler's central difference sees its true rate.
class SmoothProcess {
 public:
  SmoothProcess() = default;
  SmoothProcess(std::mt19937_64& rng, double min_period_s, double max_period_s) {
    std::uniform_real_distribution<double> log_period(std::log(min_period_s),
                                                      std::log(max_period_s));
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
    for (auto& term : terms_) {
      term.omega = 2.0 * kPi / std::exp(log_period(rng));
      term.phase = phase(rng);
    }
  }
  double operator()(double t) const {
    double sum = 0.0;
    for (const auto& term : terms_) sum += std::sin(term.omega * t + term.phase);
    return sum * std::sqrt(2.0 / 3.0);
  }

 private:
  struct Term {
    double omega = 0.0, phase = 0.0;
  };
  std::array<Term, 3> terms_{};
};

// Receiver clock: dtr (s) and its drift. The bias integrates the drift plus white frequency
// noise, the drift random-walks; 1 ms jumps (u-blox style) pull dtr back toward zero.
class ReceiverClock {
 public:
  ReceiverClock(const GnssSimOptions& o, std::uint64_t seed)
      : options_(o), rng_(seed), bias_(o.clock_initial_bias_s), drift_(o.clock_initial_drift_sps) {}

  void advance(double dt) {
    jumped_ = false;
    if (dt <= 0.0) return;
    bias_ += drift_ * dt;
    if (options_.enable_noise) {
      bias_ += options_.clock_bias_noise_s_per_sqrt_s * std::sqrt(dt) * normal_(rng_);
      drift_ += options_.clock_drift_noise_sps_per_sqrt_s * std::sqrt(dt) * normal_(rng_);
    }
    if (options_.clock_jumps) {
      const double p = options_.clock_jump_rate_per_hour * dt / 3600.0;
      if (uniform_(rng_) < p || std::fabs(bias_) > options_.clock_jump_threshold_s) {
        bias_ += bias_ >= 0.0 ? -1e-3 : 1e-3;
        jumped_ = true;
      }
    }
  }
  double bias_s() const { return bias_; }
  double drift_sps() const { return drift_; }
  bool jumped() const { return jumped_; }

 private:
  GnssSimOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  double bias_;
  double drift_;
  bool jumped_ = false;
};

struct SignalInfo {
  std::array<char, 2> code{};
  double frequency_hz = 0.0;
  double wavelength_m = 0.0;
  double code_bias_m = 0.0;
  double iono_scale = 1.0;  // (f1 / f)^2
};

// Satellite geometry at one reception instant, the light time solved.
struct Geometry {
  rtk::SatelliteState sat;
  Time transmit_time;
  double range_m = 0.0;
  rtk::AzEl look;
  double iono_l1_model_m = 0.0;
  double tropo_model_m = 0.0;
  double light_time_s = 0.0;
};

// Reception at GPST teph + reception_offset_s (teph: the epoch's time tag, also RTKLIB's
// ephemeris selection time), antenna at rx. The light time includes the modelled L1 group
// delay and the NLOS extra path. From a cold guess (no light time known) three iterations, the
// first without atmosphere, converge to < 1e-12 s; from a neighbouring solution (warm) two.
// (Every RTKLIB call formats trace strings even with tracing off: calls are worth saving.)
std::optional<Geometry> solve_geometry(const rtk::Navigation& nav,
                                       const rtk::KlobucharParameters& klobuchar, SatelliteId id,
                                       Time teph, Time model_time, double reception_offset_s,
                                       const Eigen::Vector3d& rx, double extra_path_m,
                                       std::optional<double> warm_light_time_s = std::nullopt) {
  double tau = warm_light_time_s.value_or(0.075);
  const int iterations = warm_light_time_s ? 2 : 3;
  Geometry g;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const double offset = reception_offset_s - tau;
    g.transmit_time = teph.add_seconds(offset);
    // Time has ns resolution: carry the sub-ns rest with the velocity.
    const double rest = offset - diff_seconds(g.transmit_time, teph);
    auto state = rtk::satellite_state(nav, id, g.transmit_time, teph);
    if (!state) return std::nullopt;
    state->position_ecef += state->velocity_ecef * rest;
    state->clock_bias_s += state->clock_drift_sps * rest;
    g.sat = *state;
    g.range_m = rtk::geometric_range_m(state->position_ecef, rx);
    if (warm_light_time_s || iteration > 0) {
      g.look = rtk::azimuth_elevation(rx, state->position_ecef);
      g.iono_l1_model_m = rtk::klobuchar_delay_l1_m(klobuchar, model_time, rx, g.look);
      g.tropo_model_m = rtk::saastamoinen_delay_m(model_time, rx, g.look);
    }
    tau = (g.range_m + g.iono_l1_model_m + g.tropo_model_m + extra_path_m) / kC;
  }
  g.light_time_s = tau;
  return g;
}

}  // namespace

std::array<std::array<char, 2>, 2> simulated_signals(GnssSystem system) {
  switch (system) {
    case GnssSystem::glonass:
      return {{{'1', 'C'}, {'2', 'C'}}};
    case GnssSystem::galileo:
      return {{{'1', 'C'}, {'7', 'Q'}}};
    case GnssSystem::beidou:
      return {{{'2', 'I'}, {'7', 'I'}}};
    default:
      return {{{'1', 'C'}, {'2', 'L'}}};
  }
}

void GnssSimOptions::bind(ConfigSection& s) {
  s.field("rate_hz", rate_hz, "observation rate, 1-20 Hz");
  s.field("systems", systems, "systems tracked, RINEX letters (G, R, E, C)");
  s.field("elevation_mask_deg", elevation_mask_deg, "satellites below are not tracked");
  s.field("seed", seed, "random seed of noise, ambiguities and events");
  s.field("enable_noise", enable_noise,
          "false: no noise, clock random walk, atmosphere residuals or multipath");
  s.field("outages", outages, "injected outages: [start_s, end_s, ...]");
  s.field("nlos_injections", nlos_injections,
          "injected NLOS: [start_s, end_s, extra_path_m, fraction, ...]");
  s.field("code_sigma_min_m", code_sigma_min_m, "pseudorange sigma at zenith, m");
  s.field("code_sigma_max_m", code_sigma_max_m, "pseudorange sigma at low elevation, m");
  s.field("phase_sigma_min_m", phase_sigma_min_m, "carrier phase sigma at zenith, m");
  s.field("phase_sigma_max_m", phase_sigma_max_m, "carrier phase sigma at low elevation, m");
  s.field("doppler_sigma_min_hz", doppler_sigma_min_hz, "Doppler sigma at zenith, Hz");
  s.field("doppler_sigma_max_hz", doppler_sigma_max_hz, "Doppler sigma at low elevation, Hz");
  s.field("cn0_base_dbhz", cn0_base_dbhz, "C/N0 at the horizon, dB-Hz");
  s.field("cn0_elevation_gain_db", cn0_elevation_gain_db, "C/N0 added times sin(elevation)");
  s.field("cn0_second_band_offset_db", cn0_second_band_offset_db, "C/N0 offset of band 2");
  s.field("cn0_sigma_db", cn0_sigma_db, "C/N0 jitter, dB");
  s.field("clock_initial_bias_s", clock_initial_bias_s, "receiver clock bias at start, s");
  s.field("clock_initial_drift_sps", clock_initial_drift_sps, "receiver clock drift, s/s");
  s.field("clock_bias_noise_s_per_sqrt_s", clock_bias_noise_s_per_sqrt_s,
          "clock bias random walk, s/sqrt(s)");
  s.field("clock_drift_noise_sps_per_sqrt_s", clock_drift_noise_sps_per_sqrt_s,
          "clock drift random walk, s/s/sqrt(s)");
  s.field("clock_jumps", clock_jumps, "u-blox style 1 ms receiver clock jumps");
  s.field("clock_jump_rate_per_hour", clock_jump_rate_per_hour, "random 1 ms jumps per hour");
  s.field("clock_jump_threshold_s", clock_jump_threshold_s, "|bias| beyond this jumps back");
  s.field("isb_glonass_m", isb_glonass_m, "GLONASS inter-system bias to GPS, m");
  s.field("isb_galileo_m", isb_galileo_m, "Galileo inter-system bias to GPS, m");
  s.field("isb_beidou_m", isb_beidou_m, "BeiDou inter-system bias to GPS, m");
  s.field("iono_residual_fraction", iono_residual_fraction,
          "RMS error of Klobuchar as a fraction of its delay");
  s.field("tropo_residual_zenith_m", tropo_residual_zenith_m,
          "RMS zenith error of Saastamoinen, m");
  s.field("nlos_probability", nlos_probability, "a blocked satellite is received as NLOS");
  s.field("nlos_extra_path_min_m", nlos_extra_path_min_m, "NLOS extra path, lower bound, m");
  s.field("nlos_extra_path_max_m", nlos_extra_path_max_m, "NLOS extra path, upper bound, m");
  s.field("nlos_cn0_penalty_db", nlos_cn0_penalty_db, "C/N0 loss of NLOS signals, dB");
  s.field("multipath_code_amplitude_m", multipath_code_amplitude_m, "code multipath at a wall, m");
  s.field("multipath_phase_amplitude_m", multipath_phase_amplitude_m,
          "phase multipath at a wall, m");
  s.field("multipath_decay_m", multipath_decay_m, "multipath decays as exp(-distance / this)");
  s.field("multipath_max_distance_m", multipath_max_distance_m, "no multipath beyond, m");
  s.field("cycle_slip_rate_per_hour", cycle_slip_rate_per_hour, "cycle slips per signal-hour");
  s.field("cycle_slip_flagged_fraction", cycle_slip_flagged_fraction,
          "fraction of slips with LLI set");
}

// ---- the simulator ----

struct GnssSimulator::Impl {
  enum class Mode { none, los, nlos };

  // Per-satellite state: its own random stream (so one satellite's events never shift
  // another's), the current track and blockage episode.
  struct Channel {
    SatelliteId sat;
    std::array<SignalInfo, 2> signals;
    std::mt19937_64 rng;
    SmoothProcess iono;
    std::array<double, 2> multipath_phase{};
    Mode mode = Mode::none;
    bool blocked = false;
    bool episode_nlos = false;
    double episode_extra_m = 0.0;
    std::array<double, 2> ambiguity{};
  };

  GnssSimOptions options;
  std::shared_ptr<const rtk::Navigation> nav;
  rtk::KlobucharParameters klobuchar;
  std::array<double, kNumClockSystems> isb{};
  ReceiverClock clock;
  SmoothProcess iono_common, tropo_common;
  std::vector<Channel> channels;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::uniform_real_distribution<double> uniform{0.0, 1.0};
  bool started = false;
  Time first_t, last_t;

  Impl(const GnssSimOptions& o, std::shared_ptr<const rtk::Navigation> navigation)
      : options(o), nav(std::move(navigation)), clock(o, stream_seed(o.seed, 1)) {
    validate(o);
    if (!nav) throw Error("gnss: no navigation data");
    klobuchar = rtk::klobuchar_parameters(*nav);
    isb[static_cast<int>(ClockSystem::glonass)] = o.isb_glonass_m;
    isb[static_cast<int>(ClockSystem::galileo)] = o.isb_galileo_m;
    isb[static_cast<int>(ClockSystem::beidou)] = o.isb_beidou_m;
    std::mt19937_64 common(stream_seed(o.seed, 2));
    iono_common = SmoothProcess(common, 1200.0, 7200.0);
    tropo_common = SmoothProcess(common, 1800.0, 10800.0);

    const auto systems = parse_gnss_systems(o.systems, "gnss.systems");
    for (const SatelliteId sat : rtk::satellites_in(*nav)) {
      if (std::find(systems.begin(), systems.end(), sat.system) == systems.end()) continue;
      Channel ch;
      ch.sat = sat;
      const auto codes = simulated_signals(sat.system);
      bool ok = true;
      for (int k = 0; k < 2; ++k) {
        SignalInfo& s = ch.signals[k];
        s.code = codes[k];
        s.frequency_hz = rtk::signal_frequency_hz(*nav, sat, s.code);
        ok = ok && s.frequency_hz > 0.0;
        s.wavelength_m = kC / s.frequency_hz;
        s.code_bias_m = rtk::satellite_code_bias_m(*nav, sat, s.code);
        s.iono_scale = rtk::iono_scale_from_l1(s.frequency_hz);
      }
      if (!ok) continue;
      ch.rng.seed(
          stream_seed(o.seed, 0x100 + (static_cast<std::uint64_t>(sat.system) << 8) + sat.prn));
      ch.iono = SmoothProcess(ch.rng, 1200.0, 7200.0);
      std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
      for (auto& p : ch.multipath_phase) p = phase(ch.rng);
      channels.push_back(std::move(ch));
    }
  }

  // The error terms that are smooth functions of time and geometry (zero without noise).
  struct Smooth {
    double iono_l1_m = 0.0, tropo_m = 0.0;
    std::array<double, 2> code_mp{}, phase_mp{};
  };
  Smooth smooth_terms(const Channel& ch, const Geometry& g, Time model_time,
                      double wall_distance_m) const {
    Smooth s;
    s.iono_l1_m = g.iono_l1_model_m;
    s.tropo_m = g.tropo_model_m;
    if (!options.enable_noise) return s;
    const double t = diff_seconds(model_time, first_t);
    const double sin_el = std::sin(std::max(g.look.elevation_rad, 0.05));
    s.iono_l1_m *= 1.0 + options.iono_residual_fraction *
                             (std::sqrt(0.5) * iono_common(t) + std::sqrt(0.5) * ch.iono(t));
    s.tropo_m += options.tropo_residual_zenith_m * tropo_common(t) / sin_el;
    if (wall_distance_m < options.multipath_max_distance_m) {
      const double attenuation = std::exp(-wall_distance_m / options.multipath_decay_m);
      const double reflected_path = 2.0 * wall_distance_m * std::cos(g.look.elevation_rad);
      for (int k = 0; k < 2; ++k) {
        const double psi =
            2.0 * kPi * reflected_path / ch.signals[k].wavelength_m + ch.multipath_phase[k];
        s.code_mp[k] = options.multipath_code_amplitude_m * attenuation * std::cos(psi);
        s.phase_mp[k] = options.multipath_phase_amplitude_m * attenuation * std::sin(psi);
      }
    }
    return s;
  }

  // Noise-free carrier phase in metres without the ambiguity.
  double phase_range(const Channel& ch, int k, const Geometry& g, const Smooth& s,
                     double receiver_bias_s, double extra_m) const {
    const auto cs = clock_system_of(ch.sat.system);
    return g.range_m + kC * (receiver_bias_s - g.sat.clock_bias_s) + isb[static_cast<int>(*cs)] +
           s.tropo_m - s.iono_l1_m * ch.signals[k].iono_scale + extra_m + s.phase_mp[k];
  }

  GnssSimEpoch simulate(Time t, const Eigen::Vector3d& antenna, const Eigen::Vector3d& velocity,
                        const VisibilityFunction& visibility) {
    if (started && t <= last_t) throw Error("gnss: epochs must come in increasing time");
    const double dt = started ? diff_seconds(t, last_t) : 1.0 / options.rate_hz;
    if (!started) first_t = t;
    clock.advance(started ? dt : 0.0);
    started = true;
    last_t = t;

    const double dtr = clock.bias_s();
    const double drift = clock.drift_sps();
    const Eigen::Vector3d rx = antenna - velocity * dtr;

    GnssSimEpoch out;
    out.epoch.t = t;
    GnssEpochTruth& truth = out.truth;
    truth.t = t;
    truth.receiver_clock_bias_s = dtr;
    truth.receiver_clock_drift_sps = drift;
    truth.clock_jumped = clock.jumped();
    truth.antenna_ecef = rx;
    truth.inter_system_bias_m = isb;

    const double mask = options.elevation_mask_deg * kPi / 180.0;
    for (Channel& ch : channels) {
      auto geometry = solve_geometry(*nav, klobuchar, ch.sat, t, t, -dtr, rx, 0.0);
      if (!geometry || !geometry->sat.healthy() || geometry->look.elevation_rad <= 0.0) {
        ch.mode = Mode::none;
        ch.blocked = false;
        continue;
      }
      GnssSatelliteTruth st;
      st.sat = ch.sat;
      st.above_mask = geometry->look.elevation_rad >= mask;

      // Line of sight and the blockage episode.
      LineOfSight los;
      if (st.above_mask && visibility) los = visibility(rx, geometry->sat.position_ecef);
      st.blocked = st.above_mask && los.blocked;
      st.wall_distance_m = los.wall_distance_m;
      if (st.blocked && !ch.blocked) {
        ch.episode_nlos = uniform(ch.rng) < options.nlos_probability;
        ch.episode_extra_m =
            options.nlos_extra_path_min_m +
            (options.nlos_extra_path_max_m - options.nlos_extra_path_min_m) * uniform(ch.rng);
      }
      ch.blocked = st.blocked;
      st.nlos = st.blocked && ch.episode_nlos && los.reflection_possible;
      st.received = st.above_mask && (!st.blocked || st.nlos);
      const double extra = st.nlos ? ch.episode_extra_m : 0.0;
      st.nlos_extra_path_m = extra;
      if (extra > 0.0) {
        geometry =
            solve_geometry(*nav, klobuchar, ch.sat, t, t, -dtr, rx, extra, geometry->light_time_s);
      }
      if (!geometry) continue;
      const Geometry& g = *geometry;

      const Smooth s = smooth_terms(ch, g, t, los.wall_distance_m);
      st.azimuth_rad = g.look.azimuth_rad;
      st.elevation_rad = g.look.elevation_rad;
      st.transmit_time = g.transmit_time;
      st.satellite_ecef = g.sat.position_ecef;
      st.satellite_velocity_ecef = g.sat.velocity_ecef;
      st.satellite_clock_s = g.sat.clock_bias_s;
      st.geometric_range_m = g.range_m;
      st.iono_l1_model_m = g.iono_l1_model_m;
      st.iono_l1_m = s.iono_l1_m;
      st.tropo_model_m = g.tropo_model_m;
      st.tropo_m = s.tropo_m;

      const Mode mode = !st.received ? Mode::none : st.nlos ? Mode::nlos : Mode::los;
      const bool new_track = mode != Mode::none && mode != ch.mode;
      ch.mode = mode;
      if (mode == Mode::none) {
        truth.satellites.push_back(std::move(st));
        continue;
      }

      // Doppler: the noise-free phase an instant before and after, with the clock, antenna
      // and atmosphere at those instants.
      std::array<std::optional<Geometry>, 2> around;
      std::array<Smooth, 2> around_smooth;
      for (int side = 0; side < 2; ++side) {
        const double h = side == 0 ? -kDopplerHalfWidthS : kDopplerHalfWidthS;
        const double offset = h - (dtr + drift * h);
        const Time model_time = t.add_seconds(h);
        around[side] = solve_geometry(*nav, klobuchar, ch.sat, t, model_time, offset,
                                      antenna + velocity * offset, extra, g.light_time_s);
        if (around[side])
          around_smooth[side] = smooth_terms(ch, *around[side], model_time, los.wall_distance_m);
      }
      if (!around[0] || !around[1]) continue;

      const double el = g.look.elevation_rad;
      const double sigma_code = clamp_sigma(options.code_sigma_min_m, options.code_sigma_max_m, el);
      const double sigma_phase =
          clamp_sigma(options.phase_sigma_min_m, options.phase_sigma_max_m, el);
      const double sigma_doppler =
          clamp_sigma(options.doppler_sigma_min_hz, options.doppler_sigma_max_hz, el);
      const auto cs = clock_system_of(ch.sat.system);

      for (int k = 0; k < 2; ++k) {
        const SignalInfo& sig = ch.signals[k];
        GnssSignalTruth tr;
        tr.code = sig.code;
        tr.frequency_hz = sig.frequency_hz;
        tr.code_bias_m = sig.code_bias_m;
        tr.iono_m = s.iono_l1_m * sig.iono_scale;
        tr.code_multipath_m = s.code_mp[k];
        tr.phase_multipath_m = s.phase_mp[k];
        tr.new_track = new_track;

        std::uint8_t lli = 0;
        if (new_track) {
          ch.ambiguity[k] =
              std::uniform_int_distribution<int>(-kAmbiguityRange, kAmbiguityRange)(ch.rng);
          lli |= kLliSlip;
        } else if (uniform(ch.rng) < options.cycle_slip_rate_per_hour * dt / 3600.0) {
          int jump = std::uniform_int_distribution<int>(1, kMaxSlipCycles)(ch.rng);
          if (uniform(ch.rng) < 0.5) jump = -jump;
          ch.ambiguity[k] += jump;
          tr.slipped = true;
          tr.slip_flagged = uniform(ch.rng) < options.cycle_slip_flagged_fraction;
          if (tr.slip_flagged) lli |= kLliSlip;
        }
        tr.ambiguity_cycles = ch.ambiguity[k];

        if (options.enable_noise) {
          tr.code_noise_m = sigma_code * normal(ch.rng);
          tr.phase_noise_m = sigma_phase * normal(ch.rng);
          tr.doppler_noise_hz = sigma_doppler * normal(ch.rng);
        }
        const double phi = phase_range(ch, k, g, s, dtr, extra);
        const double phi_before = phase_range(ch, k, *around[0], around_smooth[0],
                                              dtr - drift * kDopplerHalfWidthS, extra);
        const double phi_after = phase_range(ch, k, *around[1], around_smooth[1],
                                             dtr + drift * kDopplerHalfWidthS, extra);

        GnssObservation o;
        o.sat = ch.sat;
        o.code = sig.code;
        o.frequency_hz = sig.frequency_hz;
        o.pseudorange_m = g.range_m + kC * (dtr - g.sat.clock_bias_s) + isb[static_cast<int>(*cs)] +
                          sig.code_bias_m + tr.iono_m + s.tropo_m + extra + s.code_mp[k] +
                          tr.code_noise_m;
        o.carrier_phase_cycles = (phi + tr.phase_noise_m) / sig.wavelength_m + ch.ambiguity[k];
        o.doppler_hz = -(phi_after - phi_before) / (2.0 * kDopplerHalfWidthS) / sig.wavelength_m +
                       tr.doppler_noise_hz;
        double cn0 = options.cn0_base_dbhz + options.cn0_elevation_gain_db * std::sin(el) +
                     (k == 1 ? options.cn0_second_band_offset_db : 0.0) -
                     (st.nlos ? options.nlos_cn0_penalty_db : 0.0);
        if (options.enable_noise) cn0 += options.cn0_sigma_db * normal(ch.rng);
        o.cn0_dbhz = std::round(std::clamp(cn0, 10.0, 60.0) * 1000.0) / 1000.0;
        o.lli = lli;
        o.pseudorange_std_m = sigma_code;
        o.carrier_phase_std_cycles = sigma_phase / sig.wavelength_m;
        o.doppler_std_hz = sigma_doppler;
        out.epoch.observations.push_back(o);
        st.signals.push_back(tr);
      }
      truth.satellites.push_back(std::move(st));
    }
    return out;
  }
};

GnssSimulator::GnssSimulator(const GnssSimOptions& options,
                             std::shared_ptr<const rtk::Navigation> navigation)
    : impl_(std::make_unique<Impl>(options, std::move(navigation))) {}
GnssSimulator::~GnssSimulator() = default;
GnssSimulator::GnssSimulator(GnssSimulator&&) noexcept = default;
GnssSimulator& GnssSimulator::operator=(GnssSimulator&&) noexcept = default;

GnssSimEpoch GnssSimulator::simulate(Time t, const Eigen::Vector3d& antenna_ecef,
                                     const Eigen::Vector3d& antenna_velocity_ecef,
                                     const VisibilityFunction& visibility) {
  return impl_->simulate(t, antenna_ecef, antenna_velocity_ecef, visibility);
}

double GnssSimulator::interval_s() const { return 1.0 / impl_->options.rate_hz; }
const GnssSimOptions& GnssSimulator::options() const { return impl_->options; }

}  // namespace livgo::sim
