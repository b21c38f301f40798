#include "estimator/gnss/measurement_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/lie.hpp"

namespace livgo::gnss {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

double frequency_of(const GnssObservation& observation, const rtk::Navigation& navigation) {
  if (observation.frequency_hz > 0.0) return observation.frequency_hz;
  return rtk::signal_frequency_hz(navigation, observation.sat, observation.code);
}

// The smaller C/N0 of two, NaN only when both are unknown.
double weaker_cn0(double a, double b) {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return std::min(a, b);
}

double system_factor(const NoiseOptions& options, GnssSystem system) {
  switch (system) {
    case GnssSystem::glonass:
      return options.glonass_factor;
    case GnssSystem::beidou:
      return options.beidou_factor;
    default:
      return 1.0;
  }
}

}  // namespace

// ---- code measurements ----

std::optional<CodeMeasurement> code_measurement(const GnssObservation& observation,
                                                const rtk::Navigation& navigation) {
  if (!std::isfinite(observation.pseudorange_m) || observation.pseudorange_m <= 0.0) {
    return std::nullopt;
  }
  const double f = frequency_of(observation, navigation);
  if (!(f > 0.0)) return std::nullopt;
  CodeMeasurement out;
  out.sat = observation.sat;
  out.code = observation.code;
  out.pseudorange_m = observation.pseudorange_m;
  out.frequency_hz = f;
  out.iono_scale = rtk::iono_scale_from_l1(f);
  out.code_bias_m = rtk::satellite_code_bias_m(navigation, observation.sat, observation.code);
  out.cn0_dbhz = observation.cn0_dbhz;
  out.levelled_ionosphere_l1_m = observation.ionosphere_l1_m;
  out.levelled_ionosphere_l1_std_m = observation.ionosphere_l1_std_m;
  return out;
}

IonoFreeCoefficients iono_free_coefficients(double f1_hz, double f2_hz) {
  const double f1s = f1_hz * f1_hz, f2s = f2_hz * f2_hz;
  return IonoFreeCoefficients{f1s / (f1s - f2s), f2s / (f1s - f2s)};
}

std::optional<CodeMeasurement> iono_free_code(const GnssObservation& first,
                                              const GnssObservation& second,
                                              const rtk::Navigation& navigation) {
  if (first.sat != second.sat) return std::nullopt;
  const std::optional<CodeMeasurement> a = code_measurement(first, navigation);
  const std::optional<CodeMeasurement> b = code_measurement(second, navigation);
  if (!a || !b) return std::nullopt;
  // Same band (or two GLONASS FDMA codes of one band): no ionosphere information.
  if (std::abs(a->frequency_hz - b->frequency_hz) < 1e6) return std::nullopt;
  const IonoFreeCoefficients k = iono_free_coefficients(a->frequency_hz, b->frequency_hz);
  CodeMeasurement out = *a;
  out.second_code = b->code;
  out.iono_free = true;
  out.pseudorange_m = k.a1 * a->pseudorange_m - k.a2 * b->pseudorange_m;
  out.code_bias_m = k.a1 * a->code_bias_m - k.a2 * b->code_bias_m;
  out.iono_scale = 0.0;
  out.cn0_dbhz = weaker_cn0(a->cn0_dbhz, b->cn0_dbhz);
  out.noise_factor = std::hypot(k.a1, k.a2);
  return out;
}

// ---- atmosphere ----

void AtmosphereOptions::bind(ConfigSection& s) {
  s.field("troposphere", troposphere, "Saastamoinen tropospheric delay (standard atmosphere)");
  s.field("ionosphere", ionosphere, "broadcast Klobuchar ionospheric delay (single frequency)");
  s.field("relative_humidity", relative_humidity, "relative humidity of the standard atmosphere");
}

AtmosphereDelays atmosphere_delays(const rtk::KlobucharParameters& klobuchar, Time t,
                                   const Eigen::Vector3d& receiver_ecef, const rtk::AzEl& look,
                                   const AtmosphereOptions& options) {
  AtmosphereDelays out;
  if (options.troposphere) {
    out.troposphere_m =
        rtk::saastamoinen_delay_m(t, receiver_ecef, look, options.relative_humidity);
  }
  if (options.ionosphere) {
    out.ionosphere_l1_m = rtk::klobuchar_delay_l1_m(klobuchar, t, receiver_ecef, look);
  }
  return out;
}

IonosphereCorrection ionosphere_correction(const CodeMeasurement& code,
                                           const AtmosphereDelays& atmosphere,
                                           double klobuchar_error_fraction) {
  IonosphereCorrection out;
  if (code.iono_free || code.iono_scale == 0.0) return out;
  out.delay_l1_m = atmosphere.ionosphere_l1_m;
  out.sigma_l1_m = std::abs(klobuchar_error_fraction * atmosphere.ionosphere_l1_m);
  const double m = code.levelled_ionosphere_l1_m, m_sigma = code.levelled_ionosphere_l1_std_m;
  if (!std::isfinite(m) || !(m_sigma > 0.0)) return out;
  if (!(out.sigma_l1_m > 0.0)) return IonosphereCorrection{m, m_sigma};
  const double wk = 1.0 / (out.sigma_l1_m * out.sigma_l1_m), wm = 1.0 / (m_sigma * m_sigma);
  out.delay_l1_m = (wk * out.delay_l1_m + wm * m) / (wk + wm);
  out.sigma_l1_m = std::sqrt(1.0 / (wk + wm));
  return out;
}

// ---- pseudorange ----

std::optional<PseudorangeTerm> make_pseudorange_term(const CodeMeasurement& code,
                                                     const SatelliteAtTransmission& satellite,
                                                     const AtmosphereDelays& atmosphere,
                                                     double variance_m2) {
  const std::optional<ClockSystem> clock = clock_system_of(code.sat.system);
  if (!clock) return std::nullopt;
  PseudorangeTerm term;
  term.sat = code.sat;
  term.clock = *clock;
  term.measured_m = code.pseudorange_m;
  term.satellite_ecef = satellite.state.position_ecef;
  term.satellite_clock_m = kSpeedOfLight * satellite.state.clock_bias_s;
  term.troposphere_m = atmosphere.troposphere_m;
  term.ionosphere_m = code.iono_scale * atmosphere.ionosphere_l1_m;
  term.code_bias_m = code.code_bias_m;
  term.variance_m2 = variance_m2;
  return term;
}

double predict_pseudorange(const PseudorangeTerm& term, const Eigen::Vector3d& antenna_ecef,
                           const ClockBiases& clock_bias_m) {
  return sagnac_range_m(term.satellite_ecef, antenna_ecef) + clock_bias_m[clock_index(term.clock)] -
         term.satellite_clock_m + term.troposphere_m + term.ionosphere_m + term.code_bias_m;
}

PseudorangeLinearization linearize_pseudorange(const PseudorangeTerm& term,
                                               const Eigen::Vector3d& antenna_ecef,
                                               const ClockBiases& clock_bias_m) {
  PseudorangeLinearization out;
  out.residual_m = term.measured_m - predict_pseudorange(term, antenna_ecef, clock_bias_m);
  out.d_position = range_gradient(term.satellite_ecef, antenna_ecef);
  out.d_clock[clock_index(term.clock)] = 1.0;
  out.variance_m2 = term.variance_m2;
  return out;
}

// ---- Doppler ----

double measured_range_rate_mps(const GnssObservation& observation) {
  if (!std::isfinite(observation.doppler_hz) || !(observation.frequency_hz > 0.0)) return kNaN;
  return -observation.wavelength_m() * observation.doppler_hz;
}

std::optional<DopplerTerm> make_doppler_term(const GnssObservation& observation,
                                             const SatelliteAtTransmission& satellite,
                                             double variance_m2s2, const GnssObservation* second) {
  double rate = measured_range_rate_mps(observation);
  if (!std::isfinite(rate)) return std::nullopt;
  const double second_rate = second ? measured_range_rate_mps(*second) : kNaN;
  // Same band (or two GLONASS FDMA signals of one band): no ionosphere information.
  if (std::isfinite(second_rate) && std::abs(observation.frequency_hz - second->frequency_hz) >= 1e6) {
    const IonoFreeCoefficients k =
        iono_free_coefficients(observation.frequency_hz, second->frequency_hz);
    rate = k.a1 * rate - k.a2 * second_rate;
    variance_m2s2 *= k.a1 * k.a1 + k.a2 * k.a2;
  }
  DopplerTerm term;
  term.sat = observation.sat;
  term.measured_range_rate_mps = rate;
  term.satellite_ecef = satellite.state.position_ecef;
  term.satellite_velocity_ecef = satellite.state.velocity_ecef;
  term.satellite_clock_drift_mps = kSpeedOfLight * satellite.state.clock_drift_sps;
  term.variance_m2s2 = variance_m2s2;
  return term;
}

double predict_range_rate(const DopplerTerm& term, const Eigen::Vector3d& antenna_ecef,
                          const Eigen::Vector3d& antenna_velocity_ecef, double clock_drift_mps) {
  return received_range_rate_mps(term.satellite_ecef, term.satellite_velocity_ecef, antenna_ecef,
                                 antenna_velocity_ecef) +
         clock_drift_mps - term.satellite_clock_drift_mps;
}

DopplerLinearization linearize_doppler(const DopplerTerm& term, const Eigen::Vector3d& antenna_ecef,
                                       const Eigen::Vector3d& antenna_velocity_ecef,
                                       double clock_drift_mps) {
  DopplerLinearization out;
  out.residual_mps = term.measured_range_rate_mps -
                     predict_range_rate(term, antenna_ecef, antenna_velocity_ecef, clock_drift_mps);
  out.d_velocity =
      range_rate_velocity_gradient(term.satellite_ecef, term.satellite_velocity_ecef, antenna_ecef);
  out.d_drift = 1.0;
  out.variance_m2s2 = term.variance_m2s2;
  return out;
}

// ---- TDCP ----

std::optional<TdcpTerm> make_tdcp_term(const GnssObservation& anchor_observation,
                                       const SatelliteAtTransmission& anchor_satellite,
                                       const GnssObservation& observation,
                                       const SatelliteAtTransmission& satellite,
                                       double variance_m2) {
  if (anchor_observation.sat != observation.sat || anchor_observation.code != observation.code) {
    return std::nullopt;
  }
  if (!std::isfinite(anchor_observation.carrier_phase_cycles) ||
      !std::isfinite(observation.carrier_phase_cycles) || !(observation.frequency_hz > 0.0)) {
    return std::nullopt;
  }
  const std::optional<ClockSystem> clock = clock_system_of(observation.sat.system);
  if (!clock) return std::nullopt;
  TdcpTerm term;
  term.sat = observation.sat;
  term.clock = *clock;
  term.phase_difference_m = observation.wavelength_m() * (observation.carrier_phase_cycles -
                                                          anchor_observation.carrier_phase_cycles);
  term.anchor_satellite_ecef = anchor_satellite.state.position_ecef;
  term.satellite_ecef = satellite.state.position_ecef;
  term.anchor_satellite_clock_m = kSpeedOfLight * anchor_satellite.state.clock_bias_s;
  term.satellite_clock_m = kSpeedOfLight * satellite.state.clock_bias_s;
  term.variance_m2 = variance_m2;
  return term;
}

double predict_tdcp(const TdcpTerm& term, const TdcpAnchor& anchor,
                    const Eigen::Vector3d& antenna_ecef, const ClockBiases& clock_bias_m) {
  const int c = clock_index(term.clock);
  return sagnac_range_m(term.satellite_ecef, antenna_ecef) -
         sagnac_range_m(term.anchor_satellite_ecef, anchor.antenna_ecef) + clock_bias_m[c] -
         anchor.clock_bias_m[c] - (term.satellite_clock_m - term.anchor_satellite_clock_m);
}

TdcpLinearization linearize_tdcp(const TdcpTerm& term, const TdcpAnchor& anchor,
                                 const Eigen::Vector3d& antenna_ecef,
                                 const ClockBiases& clock_bias_m) {
  TdcpLinearization out;
  out.residual_m = term.phase_difference_m - predict_tdcp(term, anchor, antenna_ecef, clock_bias_m);
  out.d_position = range_gradient(term.satellite_ecef, antenna_ecef);
  out.d_clock[clock_index(term.clock)] = 1.0;
  out.variance_m2 = term.variance_m2;
  return out;
}

// ---- lever arm ----

AntennaKinematics antenna_kinematics(const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                                     const Eigen::Vector3d& v, const Eigen::Vector3d& omega_body,
                                     const Eigen::Vector3d& lever_arm_body) {
  const Eigen::Vector3d rotation_velocity = omega_body.cross(lever_arm_body);
  AntennaKinematics out;
  out.position = p + R * lever_arm_body;
  out.velocity = v + R * rotation_velocity;
  // R Exp(d) t ~= R t + R hat(d) t = R t - R hat(t) d.
  out.dposition_drotation = -R * hat(lever_arm_body);
  out.dposition_dposition = Eigen::Matrix3d::Identity();
  out.dvelocity_drotation = -R * hat(rotation_velocity);
  out.dvelocity_dvelocity = Eigen::Matrix3d::Identity();
  // omega x t = -hat(t) omega.
  out.dvelocity_domega = -R * hat(lever_arm_body);
  return out;
}

LocalToEcef local_to_ecef(const Eigen::Matrix3d& E_R_G, const Eigen::Vector3d& E_p_G,
                          const geo::EnuFrame& enu) {
  const Eigen::Matrix3d ecef_R_enu = enu.rotation_from_ecef().transpose();
  LocalToEcef out;
  out.rotation = ecef_R_enu * E_R_G;
  out.translation = enu.origin_ecef() + ecef_R_enu * E_p_G;
  return out;
}

AntennaKinematics to_ecef(const AntennaKinematics& local, const LocalToEcef& map) {
  const Eigen::Matrix3d& A = map.rotation;
  AntennaKinematics out;
  out.position = A * local.position + map.translation;
  out.velocity = A * local.velocity;
  out.dposition_drotation = A * local.dposition_drotation;
  out.dposition_dposition = A * local.dposition_dposition;
  out.dvelocity_drotation = A * local.dvelocity_drotation;
  out.dvelocity_dvelocity = A * local.dvelocity_dvelocity;
  out.dvelocity_domega = A * local.dvelocity_domega;
  return out;
}

// ---- noise ----

void NoiseOptions::bind(ConfigSection& s) {
  s.field("model", model,
          EnumNames<VarianceModel>{{"elevation", VarianceModel::elevation},
                                   {"cn0", VarianceModel::cn0}},
          "variance model: elevation (a^2 + b^2/sin^2 el) or cn0 (a^2 + b^2 10^(dC/10))");
  s.field("code_a_m", code_a_m, "code sigma, constant part, m");
  s.field("code_b_m", code_b_m, "code sigma, elevation / C/N0 part, m");
  s.field("phase_a_m", phase_a_m, "carrier phase sigma, constant part, m");
  s.field("phase_b_m", phase_b_m, "carrier phase sigma, elevation / C/N0 part, m");
  s.field("doppler_a_mps", doppler_a_mps, "range-rate sigma, constant part, m/s");
  s.field("doppler_b_mps", doppler_b_mps, "range-rate sigma, elevation / C/N0 part, m/s");
  s.field("cn0_reference_dbhz", cn0_reference_dbhz, "C/N0 at which the cn0 model gives a^2+b^2");
  s.field("min_elevation_deg", min_elevation_deg, "elevation floor of the elevation model");
  s.field("glonass_factor", glonass_factor, "sigma factor of GLONASS");
  s.field("beidou_factor", beidou_factor, "sigma factor of BeiDou");
}

double measurement_variance(const NoiseOptions& options, Observable observable, GnssSystem system,
                            double elevation_rad, double cn0_dbhz) {
  double a = options.code_a_m, b = options.code_b_m;
  if (observable == Observable::phase) a = options.phase_a_m, b = options.phase_b_m;
  if (observable == Observable::doppler) a = options.doppler_a_mps, b = options.doppler_b_mps;
  double g = 0.0;
  if (options.model == VarianceModel::cn0 && std::isfinite(cn0_dbhz)) {
    g = std::pow(10.0, 0.1 * std::max(options.cn0_reference_dbhz - cn0_dbhz, 0.0));
  } else {
    const double s = std::sin(std::max(elevation_rad, options.min_elevation_deg * kDegToRad));
    g = 1.0 / (s * s);
  }
  const double f = system_factor(options, system);
  return f * f * (a * a + b * b * g);
}

}  // namespace livgo::gnss
