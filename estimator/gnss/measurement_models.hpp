#pragma once
// The GNSS measurement models of the filter and of SPP (paper, "GNSS Update"), each as a
// prediction plus residual and Jacobian for one satellite, so both a least-squares solver and
// the ESIKF can stack them:
//
//   pseudorange  P  = rho(p) + c dt_r[sys] - c dts + T + I(f) + b_sat(f)
//   Doppler     -lambda D = u . (v_s - v) + Sagnac rate + c dt_r_dot - c dts_dot
//   TDCP         lambda (phi_k+1 - phi_k) = rho_k+1(p) - rho_k(anchor) + c dt_r,k+1[sys]
//                                           - c dt_r,k[sys] (anchor) - c (dts_k+1 - dts_k)
//
// rho is the Sagnac-corrected range of satellite_geometry.hpp. Atmosphere and group delays
// are computed once at a linearisation point and held fixed inside a term: their dependence
// on the position is below a millimetre per metre and every solver re-forms the terms anyway.
// Jacobians are of the prediction h (residual r = z - h). Positions and velocities are ECEF;
// the lever-arm functions map a body state in a local frame G to the antenna in ECEF.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>

#include "core/config.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/satellite_geometry.hpp"

namespace livgo::gnss {

// c dt_r per ClockSystem (GPS, BeiDou, Galileo, GLONASS), m: the filter's clock block.
using ClockBiases = Eigen::Matrix<double, kNumClockSystems, 1>;
using ClockRow = Eigen::Matrix<double, 1, kNumClockSystems>;

inline int clock_index(ClockSystem system) { return static_cast<int>(system); }

// ---------------------------------------------------------------------------------------
// Code measurements

// One code measurement for the pseudorange model: a single signal, or the ionosphere-free
// combination of two signals of one satellite.
struct CodeMeasurement {
  SatelliteId sat;
  std::array<char, 2> code{{'1', 'C'}};         // the (first) signal
  std::array<char, 2> second_code{{' ', ' '}};  // the other signal of an iono-free pair
  bool iono_free = false;
  double pseudorange_m = 0.0;
  double frequency_hz = 0.0;  // of `code`
  double iono_scale = 1.0;    // times the Klobuchar L1 delay: (f_L1/f)^2; 0 when iono-free
  double code_bias_m = 0.0;   // satellite group delay contained in pseudorange_m
  double cn0_dbhz = 0.0;      // NaN when unknown; the weaker signal of a pair
  double noise_factor = 1.0;  // sigma of the measurement / sigma of one signal
  // The observation's carrier-levelled ionosphere (GnssObservation::ionosphere_l1_m; an
  // iono-free pair keeps its first signal's, which ionosphere_correction ignores); NaN: none.
  double levelled_ionosphere_l1_m = std::numeric_limits<double>::quiet_NaN();
  double levelled_ionosphere_l1_std_m = std::numeric_limits<double>::quiet_NaN();
};

// nullopt when the pseudorange is missing or the frequency unknown (observation's own, else
// RTKLIB's for the code, GLONASS channel from the navigation data).
std::optional<CodeMeasurement> code_measurement(const GnssObservation& observation,
                                                const rtk::Navigation& navigation);

// Iono-free coefficients: x_IF = a1 x1 - a2 x2, a1 = f1^2/(f1^2-f2^2), a2 = f2^2/(f1^2-f2^2).
struct IonoFreeCoefficients {
  double a1 = 0.0, a2 = 0.0;
};
IonoFreeCoefficients iono_free_coefficients(double f1_hz, double f2_hz);

// P_IF of two signals of the same satellite on different frequencies, its group delay formed
// the same way (zero for the pairs the broadcast TGD/BGD refer to), noise factor
// sqrt(a1^2 + a2^2) (about 3 for L1/L2). nullopt when not such a pair.
std::optional<CodeMeasurement> iono_free_code(const GnssObservation& first,
                                              const GnssObservation& second,
                                              const rtk::Navigation& navigation);

// ---------------------------------------------------------------------------------------
// Atmosphere

// YAML section `gnss_atmosphere`.
struct AtmosphereOptions {
  bool troposphere = true;  // Saastamoinen with the standard atmosphere
  bool ionosphere = true;   // broadcast Klobuchar (ignored for iono-free measurements)
  double relative_humidity = rtk::kStandardRelativeHumidity;
  void bind(ConfigSection& s);
};

struct AtmosphereDelays {
  double troposphere_m = 0.0;    // slant
  double ionosphere_l1_m = 0.0;  // slant, on GPS L1
};

// At the receive time tag and a receiver position; zero when switched off, or where RTKLIB's
// models give zero (satellite below the horizon, position not near the earth's surface).
AtmosphereDelays atmosphere_delays(const rtk::KlobucharParameters& klobuchar, Time t,
                                   const Eigen::Vector3d& receiver_ecef, const rtk::AzEl& look,
                                   const AtmosphereOptions& options);

// The slant ionosphere on GPS L1 a single-frequency code measurement is corrected by, m, and
// its sigma: Klobuchar's, whose error is `klobuchar_error_fraction` of itself, combined by
// inverse variance with the carrier-levelled estimate where the code carries one (the
// levelled one alone where Klobuchar is off or zero). Zero for iono-free codes.
struct IonosphereCorrection {
  double delay_l1_m = 0.0;
  double sigma_l1_m = 0.0;
};
IonosphereCorrection ionosphere_correction(const CodeMeasurement& code,
                                           const AtmosphereDelays& atmosphere,
                                           double klobuchar_error_fraction);

// ---------------------------------------------------------------------------------------
// Pseudorange

// Everything the pseudorange model needs except the receiver state.
struct PseudorangeTerm {
  SatelliteId sat;
  ClockSystem clock = ClockSystem::gps;
  double measured_m = 0.0;
  Eigen::Vector3d satellite_ecef = Eigen::Vector3d::Zero();  // at transmission
  double satellite_clock_m = 0.0;                            // c dts
  double troposphere_m = 0.0;  // slant delays at the linearisation point
  double ionosphere_m = 0.0;   // on this measurement (0 for iono-free)
  double code_bias_m = 0.0;
  double variance_m2 = 1.0;
};

// nullopt for a system without a receiver clock state (SBAS, IRNSS).
std::optional<PseudorangeTerm> make_pseudorange_term(const CodeMeasurement& code,
                                                     const SatelliteAtTransmission& satellite,
                                                     const AtmosphereDelays& atmosphere,
                                                     double variance_m2);

double predict_pseudorange(const PseudorangeTerm& term, const Eigen::Vector3d& antenna_ecef,
                           const ClockBiases& clock_bias_m);

struct PseudorangeLinearization {
  double residual_m = 0.0;                                     // measured - predicted
  Eigen::RowVector3d d_position = Eigen::RowVector3d::Zero();  // d h / d antenna ECEF
  ClockRow d_clock = ClockRow::Zero();                         // one 1 in the term's system
  double variance_m2 = 1.0;
};
PseudorangeLinearization linearize_pseudorange(const PseudorangeTerm& term,
                                               const Eigen::Vector3d& antenna_ecef,
                                               const ClockBiases& clock_bias_m);

// ---------------------------------------------------------------------------------------
// Doppler

// -lambda D (RTKLIB sign: positive D when approaching), m/s; NaN when D or f is missing.
double measured_range_rate_mps(const GnssObservation& observation);

struct DopplerTerm {
  SatelliteId sat;
  double measured_range_rate_mps = 0.0;  // -lambda D
  Eigen::Vector3d satellite_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d satellite_velocity_ecef = Eigen::Vector3d::Zero();
  double satellite_clock_drift_mps = 0.0;  // c dts_dot
  double variance_m2s2 = 1.0;
};

// nullopt when the observation has no usable Doppler. With `second` (another signal of the
// satellite) the range rate is the two Dopplers' iono-free combination, a1 r1 - a2 r2
// (iono_free_coefficients), its variance times a1^2 + a2^2 (8.9 for L1/L2): a carrier's
// Doppler carries the rate of the ionosphere's change, which no model here predicts, with the
// phase's sign, (f_L1/f)^2 times the L1 rate, and the combination removes it. A `second`
// without a Doppler, or in the same band, leaves the one signal's.
std::optional<DopplerTerm> make_doppler_term(const GnssObservation& observation,
                                             const SatelliteAtTransmission& satellite,
                                             double variance_m2s2,
                                             const GnssObservation* second = nullptr);

// The receiver clock drift is common to all systems (c dt_r_dot, m/s).
double predict_range_rate(const DopplerTerm& term, const Eigen::Vector3d& antenna_ecef,
                          const Eigen::Vector3d& antenna_velocity_ecef, double clock_drift_mps);

struct DopplerLinearization {
  double residual_mps = 0.0;
  Eigen::RowVector3d d_velocity = Eigen::RowVector3d::Zero();  // d h / d antenna ECEF velocity
  double d_drift = 1.0;
  double variance_m2s2 = 1.0;
};
DopplerLinearization linearize_doppler(const DopplerTerm& term, const Eigen::Vector3d& antenna_ecef,
                                       const Eigen::Vector3d& antenna_velocity_ecef,
                                       double clock_drift_mps);

// ---------------------------------------------------------------------------------------
// TDCP with a fixed anchor (paper eq. tdcp_final_compact)

// The previous posterior, held constant: antenna position and clocks at epoch k.
struct TdcpAnchor {
  Eigen::Vector3d antenna_ecef = Eigen::Vector3d::Zero();
  ClockBiases clock_bias_m = ClockBiases::Zero();
};

struct TdcpTerm {
  SatelliteId sat;
  ClockSystem clock = ClockSystem::gps;
  double phase_difference_m = 0.0;                                  // lambda (phi_k+1 - phi_k)
  Eigen::Vector3d anchor_satellite_ecef = Eigen::Vector3d::Zero();  // epoch k, at transmission
  Eigen::Vector3d satellite_ecef = Eigen::Vector3d::Zero();         // epoch k+1
  double anchor_satellite_clock_m = 0.0;
  double satellite_clock_m = 0.0;
  double variance_m2 = 1.0;  // of the difference (twice one phase's)
};

// From the same signal at two epochs (cycle-slip free: the caller's CycleSlipDetector says so)
// and the satellite at both transmissions. nullopt when a phase or the frequency is missing,
// the signals differ, or the system has no clock state.
std::optional<TdcpTerm> make_tdcp_term(const GnssObservation& anchor_observation,
                                       const SatelliteAtTransmission& anchor_satellite,
                                       const GnssObservation& observation,
                                       const SatelliteAtTransmission& satellite,
                                       double variance_m2);

double predict_tdcp(const TdcpTerm& term, const TdcpAnchor& anchor,
                    const Eigen::Vector3d& antenna_ecef, const ClockBiases& clock_bias_m);

struct TdcpLinearization {
  double residual_m = 0.0;
  Eigen::RowVector3d d_position = Eigen::RowVector3d::Zero();  // epoch k+1 antenna ECEF
  ClockRow d_clock = ClockRow::Zero();                         // epoch k+1 clock
  double variance_m2 = 1.0;
};
TdcpLinearization linearize_tdcp(const TdcpTerm& term, const TdcpAnchor& anchor,
                                 const Eigen::Vector3d& antenna_ecef,
                                 const ClockBiases& clock_bias_m);

// ---------------------------------------------------------------------------------------
// Lever arm: body state -> antenna

// Antenna position and velocity with their Jacobians w.r.t. the body state it came from:
// rotation (right perturbation R Exp(dtheta), core/lie.hpp), position, velocity and the body
// angular rate (the gyro bias enters through omega = omega_meas - b_g, so d/d b_g = -d/d omega).
struct AntennaKinematics {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d dposition_drotation = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dposition_dposition = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d dvelocity_drotation = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dvelocity_dvelocity = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d dvelocity_domega = Eigen::Matrix3d::Zero();
};

// p_ant = p + R t, v_ant = v + R (omega x t), in the frame p, v, R live in.
AntennaKinematics antenna_kinematics(const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                                     const Eigen::Vector3d& v, const Eigen::Vector3d& omega_body,
                                     const Eigen::Vector3d& lever_arm_body);

// A fixed rigid map of the filter's local frame G into ECEF: x_ecef = rotation x_G + translation.
struct LocalToEcef {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// G -> E by E_R_G, E_p_G (the GNSS alignment), then E -> ECEF by the ENU frame's origin.
LocalToEcef local_to_ecef(const Eigen::Matrix3d& E_R_G, const Eigen::Vector3d& E_p_G,
                          const geo::EnuFrame& enu);

// The antenna kinematics in ECEF: values mapped, every Jacobian left-multiplied by the
// rotation (the map is constant, so the chain is exact).
AntennaKinematics to_ecef(const AntennaKinematics& local, const LocalToEcef& map);

// ---------------------------------------------------------------------------------------
// Measurement noise

enum class VarianceModel { elevation, cn0 };
enum class Observable { code, phase, doppler };

// YAML section `gnss_noise`. sigma^2 = f_sys^2 (a^2 + b^2 g), with g = 1/sin^2(el) for the
// elevation model (RTKLIB-like) and g = 10^(max(cn0_ref - cn0, 0)/10) for the C/N0 model
// (falls back to elevation when C/N0 is unknown). Both give a^2 + b^2 at the zenith /
// at the reference C/N0.
struct NoiseOptions {
  VarianceModel model = VarianceModel::elevation;
  double code_a_m = 0.3, code_b_m = 0.3;  // RTKLIB: eratio 100 x err 0.003 m
  double phase_a_m = 0.003, phase_b_m = 0.003;
  double doppler_a_mps = 0.05, doppler_b_mps = 0.05;
  double cn0_reference_dbhz = 50.0;
  double min_elevation_deg = 5.0;  // below, the elevation model is held at this angle
  double glonass_factor = 1.5;     // RTKLIB EFACT_GLO
  double beidou_factor = 1.0;
  void bind(ConfigSection& s);
};

double measurement_variance(const NoiseOptions& options, Observable observable, GnssSystem system,
                            double elevation_rad, double cn0_dbhz);

}  // namespace livgo::gnss
