// GNSS measurement models, lever arm and integrity functions: every analytic Jacobian against
// central differences (Basalt style: perturb each error-state direction by +-h), the
// iono-free combination, the variance models, masks, chi-square quantiles and the gate, and
// the cycle-slip detector on constructed phase tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "core/geodesy/enu_frame.hpp"
#include "core/lie.hpp"
#include "core/rtklib/navigation.hpp"
#include "estimator/gnss/integrity.hpp"
#include "estimator/gnss/measurement_models.hpp"
#include "estimator/gnss/satellite_geometry.hpp"
#include "sim/gnss_constellation.hpp"

namespace livgo::gnss {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// d f(x0 + d) / d d at d = 0 by central differences; f receives the perturbation d.
Eigen::MatrixXd numeric_jacobian(const VectorFunction& f, int dim, double h) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dim);
  const Eigen::Index rows = f(zero).size();
  Eigen::MatrixXd J(rows, dim);
  for (int k = 0; k < dim; ++k) {
    Eigen::VectorXd d = zero;
    d[k] = h;
    const Eigen::VectorXd plus = f(d);
    d[k] = -h;
    const Eigen::VectorXd minus = f(d);
    J.col(k) = (plus - minus) / (2.0 * h);
  }
  return J;
}

Eigen::VectorXd scalar(double v) { return Eigen::VectorXd::Constant(1, v); }

// Nagoya (the Septentrio rover's neighbourhood) and a satellite 20 000 km up and sideways.
const Eigen::Vector3d kReceiver(-3817680.98, 3562840.07, 3650158.45);
const Eigen::Vector3d kReceiverVelocity(3.0, -1.5, 0.7);
const Eigen::Vector3d kSatellite(-12e6, 18e6, 16e6);
const Eigen::Vector3d kSatelliteVelocity(2100.0, 1300.0, -2400.0);
const Eigen::Vector3d kSatellite2(-15.5e6, 9e6, 19.5e6);

ClockBiases test_clocks() {
  ClockBiases c;
  c << 1234.5, -300.25, 87.0, 4321.0;
  return c;
}

PseudorangeTerm pseudorange_term(ClockSystem system) {
  PseudorangeTerm t;
  t.sat = SatelliteId{GnssSystem::galileo, 11};
  t.clock = system;
  t.measured_m = 2.25e7;
  t.satellite_ecef = kSatellite;
  t.satellite_clock_m = 4567.8;
  t.troposphere_m = 3.1;
  t.ionosphere_m = 6.2;
  t.code_bias_m = -1.4;
  t.variance_m2 = 0.5;
  return t;
}

TEST(GnssGeometry, RangeGradientMatchesCentralDifferences) {
  const Eigen::RowVector3d analytic = range_gradient(kSatellite, kReceiver);
  const Eigen::MatrixXd numeric = numeric_jacobian(
      [&](const Eigen::VectorXd& d) {
        return scalar(sagnac_range_m(kSatellite, kReceiver + Eigen::Vector3d(d)));
      },
      3, 1.0);
  EXPECT_LT((analytic - numeric).norm(), 1e-8) << analytic << "\n" << numeric;
  // The Sagnac part is what distinguishes it from -unit: OMGE |rs| / c, a few microradians.
  const Eigen::RowVector3d unit = (kSatellite - kReceiver).normalized().transpose();
  EXPECT_GT((analytic + unit).norm(), 2e-6);
}

TEST(GnssGeometry, SagnacRangeIsRtklibGeodist) {
  const std::optional<LineOfSight> los = line_of_sight(kSatellite, kReceiver);
  ASSERT_TRUE(los);
  EXPECT_NEAR(los->range_m, sagnac_range_m(kSatellite, kReceiver), 1e-6);
  EXPECT_LT((los->unit - (kSatellite - kReceiver).normalized()).norm(), 1e-12);
  EXPECT_GT(los->look.elevation_rad, 0.0);
  EXPECT_FALSE(line_of_sight(Eigen::Vector3d(1e5, 0, 0), kReceiver));
}

TEST(GnssGeometry, RangeRateIsTheTimeDerivativeOfTheRange) {
  const double dt = 1e-3;
  const double numeric =
      (sagnac_range_m(kSatellite + kSatelliteVelocity * dt, kReceiver + kReceiverVelocity * dt) -
       sagnac_range_m(kSatellite - kSatelliteVelocity * dt, kReceiver - kReceiverVelocity * dt)) /
      (2.0 * dt);
  EXPECT_NEAR(sagnac_range_rate_mps(kSatellite, kSatelliteVelocity, kReceiver, kReceiverVelocity),
              numeric, 1e-5);
  const Eigen::RowVector3d analytic =
      range_rate_velocity_gradient(kSatellite, kSatelliteVelocity, kReceiver);
  const Eigen::MatrixXd J = numeric_jacobian(
      [&](const Eigen::VectorXd& d) {
        return scalar(received_range_rate_mps(kSatellite, kSatelliteVelocity, kReceiver,
                                              kReceiverVelocity + Eigen::Vector3d(d)));
      },
      3, 1.0);
  EXPECT_LT((analytic - J).norm(), 1e-10);
}

TEST(GnssGeometry, TheReceivedRangeRateIsTheRateOverReceiveTime) {
  // The range a signal received at t travelled: from where the satellite was when it left
  // (light-time iteration; kSatellite is there for the signal received at t = 0) to the
  // receiver at t. Its rate over t, numerically, against the model; the plain geometric rate
  // misses it by about rate^2 / c.
  const double tau0 = sagnac_range_m(kSatellite, kReceiver) / kSpeedOfLight;
  auto received_range = [&](double t) {
    const Eigen::Vector3d receiver = kReceiver + kReceiverVelocity * t;
    auto satellite = [&](double tau) { return kSatellite + kSatelliteVelocity * (t - tau + tau0); };
    double tau = tau0;
    for (int i = 0; i < 8; ++i) tau = sagnac_range_m(satellite(tau), receiver) / kSpeedOfLight;
    return sagnac_range_m(satellite(tau), receiver);
  };
  const double h = 1e-3;
  const double numeric = (received_range(h) - received_range(-h)) / (2.0 * h);
  const double model =
      received_range_rate_mps(kSatellite, kSatelliteVelocity, kReceiver, kReceiverVelocity);
  const double geometric =
      sagnac_range_rate_mps(kSatellite, kSatelliteVelocity, kReceiver, kReceiverVelocity);
  EXPECT_NEAR(model, numeric, 2e-5);
  EXPECT_GT(std::abs(geometric - numeric), 20.0 * std::abs(model - numeric));
}

TEST(GnssModels, AnIonoFreeDopplerTermRemovesTheIonosphereRate) {
  // A range rate of -420.3 m/s and an L1 ionosphere growing by 4 mm/s: each carrier's range
  // rate is the geometry's less (f_L1/f)^2 times that (the phase advances); the term from both
  // gives the geometry's back, its variance the combination's.
  const double f1 = 1575.42e6, f2 = 1227.60e6, rate = -420.3, iono_l1_rate = 0.004;
  GnssObservation l1, l2;
  l1.frequency_hz = f1;
  l2.frequency_hz = f2;
  l1.code = {'1', 'C'};
  l2.code = {'2', 'L'};
  l1.doppler_hz = -(rate - iono_l1_rate) / (kSpeedOfLight / f1);
  l2.doppler_hz = -(rate - iono_l1_rate * (f1 / f2) * (f1 / f2)) / (kSpeedOfLight / f2);
  const SatelliteAtTransmission satellite{};
  const std::optional<DopplerTerm> single = make_doppler_term(l1, satellite, 1e-4);
  const std::optional<DopplerTerm> combined = make_doppler_term(l1, satellite, 1e-4, &l2);
  ASSERT_TRUE(single && combined);
  EXPECT_NEAR(single->measured_range_rate_mps, rate - iono_l1_rate, 1e-9);
  EXPECT_NEAR(combined->measured_range_rate_mps, rate, 1e-9);
  EXPECT_NEAR(combined->variance_m2s2 / 1e-4, 2.978 * 2.978, 1e-2);
  // A second signal in the same band, or without a Doppler: the one signal's term.
  GnssObservation same_band = l1;
  same_band.code = {'1', 'W'};
  EXPECT_NEAR(make_doppler_term(l1, satellite, 1e-4, &same_band)->measured_range_rate_mps,
              rate - iono_l1_rate, 1e-9);
  l2.doppler_hz = std::numeric_limits<double>::quiet_NaN();
  const std::optional<DopplerTerm> no_second = make_doppler_term(l1, satellite, 1e-4, &l2);
  ASSERT_TRUE(no_second);
  EXPECT_NEAR(no_second->measured_range_rate_mps, rate - iono_l1_rate, 1e-9);
  EXPECT_NEAR(no_second->variance_m2s2, 1e-4, 1e-15);
}

TEST(GnssModels, PseudorangeJacobians) {
  for (ClockSystem system :
       {ClockSystem::gps, ClockSystem::beidou, ClockSystem::galileo, ClockSystem::glonass}) {
    const PseudorangeTerm term = pseudorange_term(system);
    const ClockBiases clocks = test_clocks();
    const PseudorangeLinearization lin = linearize_pseudorange(term, kReceiver, clocks);
    EXPECT_NEAR(lin.residual_m, term.measured_m - predict_pseudorange(term, kReceiver, clocks),
                1e-9);
    const Eigen::MatrixXd J = numeric_jacobian(
        [&](const Eigen::VectorXd& d) {
          return scalar(predict_pseudorange(term, kReceiver + Eigen::Vector3d(d.head<3>()),
                                            clocks + ClockBiases(d.tail<kNumClockSystems>())));
        },
        3 + kNumClockSystems, 1.0);
    EXPECT_LT((J.leftCols<3>() - lin.d_position).norm(), 1e-8);
    EXPECT_LT((J.rightCols<kNumClockSystems>() - lin.d_clock).norm(), 1e-8);
    EXPECT_EQ(lin.d_clock[clock_index(system)], 1.0);
    EXPECT_EQ(lin.variance_m2, term.variance_m2);
  }
}

TEST(GnssModels, PseudorangePredictionAddsEveryTerm) {
  const PseudorangeTerm term = pseudorange_term(ClockSystem::glonass);
  const ClockBiases clocks = test_clocks();
  const double expected =
      sagnac_range_m(kSatellite, kReceiver) + clocks[3] - 4567.8 + 3.1 + 6.2 - 1.4;
  EXPECT_NEAR(predict_pseudorange(term, kReceiver, clocks), expected, 1e-7);
}

DopplerTerm doppler_term() {
  DopplerTerm t;
  t.sat = SatelliteId{GnssSystem::gps, 5};
  t.measured_range_rate_mps = -512.25;
  t.satellite_ecef = kSatellite;
  t.satellite_velocity_ecef = kSatelliteVelocity;
  t.satellite_clock_drift_mps = 0.003;
  t.variance_m2s2 = 0.01;
  return t;
}

TEST(GnssModels, DopplerJacobians) {
  const DopplerTerm term = doppler_term();
  const double drift = 42.0;
  const DopplerLinearization lin = linearize_doppler(term, kReceiver, kReceiverVelocity, drift);
  EXPECT_NEAR(
      lin.residual_mps,
      term.measured_range_rate_mps - predict_range_rate(term, kReceiver, kReceiverVelocity, drift),
      1e-12);
  const Eigen::MatrixXd J = numeric_jacobian(
      [&](const Eigen::VectorXd& d) {
        return scalar(predict_range_rate(
            term, kReceiver, kReceiverVelocity + Eigen::Vector3d(d.head<3>()), drift + d[3]));
      },
      4, 0.5);
  EXPECT_LT((J.leftCols<3>() - lin.d_velocity).norm(), 1e-9);
  EXPECT_NEAR(J(0, 3), lin.d_drift, 1e-9);
}

TEST(GnssModels, DopplerSignIsRtklibs) {
  GnssObservation o;
  o.sat = SatelliteId{GnssSystem::gps, 5};
  o.frequency_hz = rtk::kFrequencyL1;
  o.doppler_hz = 1000.0;  // approaching: the range shrinks
  EXPECT_NEAR(measured_range_rate_mps(o), -1000.0 * kSpeedOfLight / rtk::kFrequencyL1, 1e-9);
  o.doppler_hz = kNaN;
  EXPECT_TRUE(std::isnan(measured_range_rate_mps(o)));
}

TEST(GnssModels, TdcpJacobiansAndAnchorIsConstant) {
  TdcpTerm term;
  term.sat = SatelliteId{GnssSystem::beidou, 23};
  term.clock = ClockSystem::beidou;
  term.phase_difference_m = -250.0;
  term.anchor_satellite_ecef = kSatellite - kSatelliteVelocity;
  term.satellite_ecef = kSatellite;
  term.anchor_satellite_clock_m = 100.0;
  term.satellite_clock_m = 100.02;
  term.variance_m2 = 2e-5;
  TdcpAnchor anchor;
  anchor.antenna_ecef = kReceiver - kReceiverVelocity;
  anchor.clock_bias_m = test_clocks();
  const ClockBiases clocks = test_clocks() + ClockBiases::Constant(0.3);
  const TdcpLinearization lin = linearize_tdcp(term, anchor, kReceiver, clocks);
  EXPECT_NEAR(lin.residual_m,
              term.phase_difference_m - predict_tdcp(term, anchor, kReceiver, clocks), 1e-9);
  const Eigen::MatrixXd J = numeric_jacobian(
      [&](const Eigen::VectorXd& d) {
        return scalar(predict_tdcp(term, anchor, kReceiver + Eigen::Vector3d(d.head<3>()),
                                   clocks + ClockBiases(d.tail<kNumClockSystems>())));
      },
      3 + kNumClockSystems, 1.0);
  EXPECT_LT((J.leftCols<3>() - lin.d_position).norm(), 1e-8);
  EXPECT_LT((J.rightCols<kNumClockSystems>() - lin.d_clock).norm(), 1e-8);
  EXPECT_EQ(lin.d_clock[clock_index(ClockSystem::beidou)], 1.0);
  // The prediction is the range change plus the clock changes.
  const double expected = sagnac_range_m(kSatellite, kReceiver) -
                          sagnac_range_m(term.anchor_satellite_ecef, anchor.antenna_ecef) + 0.3 -
                          0.02;
  EXPECT_NEAR(predict_tdcp(term, anchor, kReceiver, clocks), expected, 1e-6);
}

// ---- lever arm ----

struct Body {
  Eigen::Matrix3d R = so3::exp(Eigen::Vector3d(0.3, -0.7, 1.9));
  Eigen::Vector3d p{12.0, -4.0, 1.5};
  Eigen::Vector3d v{2.5, 1.0, -0.3};
  Eigen::Vector3d omega{0.2, -0.5, 0.9};
  Eigen::Vector3d lever{0.35, -0.12, 0.8};
};

// Body error state layout for the tests: [dtheta, dp, dv, domega].
AntennaKinematics perturbed(const Body& b, const Eigen::VectorXd& d) {
  return antenna_kinematics(b.R * so3::exp(d.segment<3>(0)), b.p + d.segment<3>(3),
                            b.v + d.segment<3>(6), b.omega + d.segment<3>(9), b.lever);
}

Eigen::MatrixXd analytic_body_jacobian(const AntennaKinematics& a) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 12);
  J.block<3, 3>(0, 0) = a.dposition_drotation;
  J.block<3, 3>(0, 3) = a.dposition_dposition;
  J.block<3, 3>(3, 0) = a.dvelocity_drotation;
  J.block<3, 3>(3, 6) = a.dvelocity_dvelocity;
  J.block<3, 3>(3, 9) = a.dvelocity_domega;
  return J;
}

Eigen::VectorXd stacked(const AntennaKinematics& a) {
  Eigen::VectorXd out(6);
  out << a.position, a.velocity;
  return out;
}

TEST(GnssLeverArm, ValuesAndJacobians) {
  const Body b;
  const AntennaKinematics a = antenna_kinematics(b.R, b.p, b.v, b.omega, b.lever);
  EXPECT_LT((a.position - (b.p + b.R * b.lever)).norm(), 1e-12);
  EXPECT_LT((a.velocity - (b.v + b.R * b.omega.cross(b.lever))).norm(), 1e-12);
  const Eigen::MatrixXd numeric = numeric_jacobian(
      [&](const Eigen::VectorXd& d) { return stacked(perturbed(b, d)); }, 12, 1e-5);
  EXPECT_LT((analytic_body_jacobian(a) - numeric).norm(), 1e-7) << numeric;
}

TEST(GnssLeverArm, ChainThroughEnuAndEcef) {
  const Body b;
  const geo::EnuFrame enu(geo::Geodetic{35.13469901, 136.97757549, 104.8626});
  const Eigen::Matrix3d E_R_G = so3::exp(Eigen::Vector3d(0.01, -0.02, 0.8));
  const Eigen::Vector3d E_p_G(100.0, -50.0, 3.0);
  const LocalToEcef map = local_to_ecef(E_R_G, E_p_G, enu);
  const AntennaKinematics a = to_ecef(antenna_kinematics(b.R, b.p, b.v, b.omega, b.lever), map);
  // Against the ENU frame's own conversion.
  const Eigen::Vector3d enu_position = E_R_G * (b.p + b.R * b.lever) + E_p_G;
  EXPECT_LT((a.position - enu.to_ecef(enu_position)).norm(), 1e-6);
  const Eigen::MatrixXd numeric = numeric_jacobian(
      [&](const Eigen::VectorXd& d) { return stacked(to_ecef(perturbed(b, d), map)); }, 12, 1e-3);
  // ECEF magnitudes (6e6 m) cost a few digits in the differences.
  EXPECT_LT((analytic_body_jacobian(a) - numeric).norm(), 1e-5) << numeric;
}

TEST(GnssLeverArm, PseudorangeAndDopplerChainedToTheBodyState) {
  const Body b;
  const geo::EnuFrame enu(geo::Geodetic{35.13469901, 136.97757549, 104.8626});
  const LocalToEcef map =
      local_to_ecef(so3::exp(Eigen::Vector3d(0.0, 0.0, 0.4)), Eigen::Vector3d(5, 6, 7), enu);
  const PseudorangeTerm pr = pseudorange_term(ClockSystem::gps);
  const DopplerTerm dop = doppler_term();
  const ClockBiases clocks = test_clocks();
  const double drift = 1.5;
  const AntennaKinematics a = to_ecef(antenna_kinematics(b.R, b.p, b.v, b.omega, b.lever), map);
  // H of the filter: the model's row times the lever-arm chain.
  const PseudorangeLinearization lp = linearize_pseudorange(pr, a.position, clocks);
  const DopplerLinearization ld = linearize_doppler(dop, a.position, a.velocity, drift);
  Eigen::MatrixXd analytic = Eigen::MatrixXd::Zero(2, 12);
  analytic.block<1, 3>(0, 0) = lp.d_position * a.dposition_drotation;
  analytic.block<1, 3>(0, 3) = lp.d_position * a.dposition_dposition;
  analytic.block<1, 3>(1, 0) = ld.d_velocity * a.dvelocity_drotation;
  analytic.block<1, 3>(1, 6) = ld.d_velocity * a.dvelocity_dvelocity;
  analytic.block<1, 3>(1, 9) = ld.d_velocity * a.dvelocity_domega;
  // The Doppler prediction also moves with the position through the line of sight; the
  // filter neglects that (1e-7 per m), so the numeric version holds the position fixed.
  const Eigen::MatrixXd numeric = numeric_jacobian(
      [&](const Eigen::VectorXd& d) {
        const AntennaKinematics x = to_ecef(perturbed(b, d), map);
        Eigen::VectorXd out(2);
        out << predict_pseudorange(pr, x.position, clocks),
            predict_range_rate(dop, a.position, x.velocity, drift);
        return out;
      },
      12, 1e-3);
  EXPECT_LT((analytic - numeric).norm(), 1e-4) << analytic << "\n" << numeric;
}

// ---- measurements from observations ----

std::shared_ptr<rtk::Navigation> simulated_navigation(Time& epoch) {
  sim::GnssConstellationOptions options;
  options.duration_s = 7200.0;
  const sim::GnssConstellation c = sim::generate_constellation(options);
  epoch = sim::constellation_epoch(options);
  return std::make_shared<rtk::Navigation>(rtk::make_navigation(c.kepler, c.glonass, c.klobuchar));
}

TEST(GnssModels, SatelliteAtTransmissionSolvesTheLightTime) {
  Time epoch;
  const auto nav = simulated_navigation(epoch);
  const Time t = epoch.add_seconds(900.0);
  const double pseudorange = 2.61e7;
  for (const SatelliteId sat : {SatelliteId{GnssSystem::galileo, 3}, SatelliteId{GnssSystem::gps, 5},
                                SatelliteId{GnssSystem::glonass, 2}, SatelliteId{GnssSystem::beidou, 8}}) {
    const std::optional<SatelliteAtTransmission> s = satellite_at_transmission(*nav, sat, t, pseudorange);
    if (!s) continue;  // not in this constellation
    const double expected_s = -pseudorange / kSpeedOfLight - s->state.clock_bias_s;
    EXPECT_NEAR(diff_seconds(s->transmit_time, t), expected_s, 2e-9);
    // One RTKLIB evaluation carried over the clock correction by velocity and drift: the same
    // as evaluating at the transmission instant, to a micrometre and a picosecond.
    const auto direct = rtk::satellite_state(*nav, sat, s->transmit_time, t);
    ASSERT_TRUE(direct);
    EXPECT_LT((direct->position_ecef - s->state.position_ecef).norm(), 1e-6) << sat.to_string();
    EXPECT_NEAR(direct->clock_bias_s, s->state.clock_bias_s, 1e-12) << sat.to_string();
    EXPECT_LT((direct->velocity_ecef - s->state.velocity_ecef).norm(), 1e-3) << sat.to_string();
  }
  const SatelliteId sat{GnssSystem::galileo, 3};
  ASSERT_TRUE(satellite_at_transmission(*nav, sat, t, pseudorange));
  EXPECT_FALSE(satellite_at_transmission(*nav, sat, t, kNaN));
  EXPECT_FALSE(satellite_at_transmission(*nav, SatelliteId{GnssSystem::qzss, 1}, t, pseudorange));
}

GnssObservation observation(SatelliteId sat, std::array<char, 2> code, double f, double p) {
  GnssObservation o;
  o.sat = sat;
  o.code = code;
  o.frequency_hz = f;
  o.pseudorange_m = p;
  o.cn0_dbhz = 45.0;
  return o;
}

TEST(GnssModels, IonoFreeCombinationRemovesTheIonosphere) {
  Time epoch;
  const auto nav = simulated_navigation(epoch);
  const SatelliteId sat{GnssSystem::gps, 7};
  const double f1 = rtk::kFrequencyL1, f2 = 1.22760e9;
  const double rho = 2.2e7, iono_l1 = 7.5;
  const double b1 = rtk::satellite_code_bias_m(*nav, sat, {'1', 'C'});
  const double b2 = rtk::satellite_code_bias_m(*nav, sat, {'2', 'L'});
  GnssObservation o1 = observation(sat, {'1', 'C'}, f1, rho + iono_l1 + b1);
  GnssObservation o2 = observation(sat, {'2', 'L'}, f2, rho + iono_l1 * (f1 / f2) * (f1 / f2) + b2);
  o2.cn0_dbhz = 38.0;
  const std::optional<CodeMeasurement> single = code_measurement(o2, *nav);
  ASSERT_TRUE(single);
  EXPECT_NEAR(single->iono_scale, (f1 / f2) * (f1 / f2), 1e-12);
  EXPECT_NEAR(single->code_bias_m, b2, 1e-12);
  const std::optional<CodeMeasurement> c = iono_free_code(o1, o2, *nav);
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->iono_free);
  EXPECT_EQ(c->iono_scale, 0.0);
  // The broadcast TGD cancels in the L1/L2 combination, the ionosphere too.
  EXPECT_NEAR(c->code_bias_m, 0.0, 1e-9);
  EXPECT_NEAR(c->pseudorange_m, rho, 1e-6);
  EXPECT_NEAR(c->noise_factor, 2.978, 1e-3);
  EXPECT_EQ(c->cn0_dbhz, 38.0);
  EXPECT_FALSE(iono_free_code(o1, o1, *nav));  // same frequency
  GnssObservation other = o2;
  other.sat = SatelliteId{GnssSystem::gps, 8};
  EXPECT_FALSE(iono_free_code(o1, other, *nav));
}

TEST(GnssModels, TermsFromObservations) {
  Time epoch;
  const auto nav = simulated_navigation(epoch);
  const Time t = epoch.add_seconds(600.0);
  const SatelliteId sat{GnssSystem::beidou, 25};
  GnssObservation o = observation(sat, {'2', 'I'}, 0.0, 2.4e7);  // frequency from RTKLIB
  o.doppler_hz = -1200.0;
  const auto s = satellite_at_transmission(*nav, sat, t, o.pseudorange_m);
  ASSERT_TRUE(s);
  const std::optional<CodeMeasurement> code = code_measurement(o, *nav);
  ASSERT_TRUE(code);
  EXPECT_NEAR(code->frequency_hz, 1.561098e9, 1.0);
  const AtmosphereDelays atm{2.5, 4.0};
  const std::optional<PseudorangeTerm> term = make_pseudorange_term(*code, *s, atm, 1.0);
  ASSERT_TRUE(term);
  EXPECT_EQ(term->clock, ClockSystem::beidou);
  EXPECT_NEAR(term->ionosphere_m, 4.0 * code->iono_scale, 1e-12);
  EXPECT_NEAR(term->satellite_clock_m, kSpeedOfLight * s->state.clock_bias_s, 1e-6);
  // No Doppler without a frequency on the observation itself.
  EXPECT_FALSE(make_doppler_term(o, *s, 1.0));
  o.frequency_hz = code->frequency_hz;
  const std::optional<DopplerTerm> doppler = make_doppler_term(o, *s, 1.0);
  ASSERT_TRUE(doppler);
  EXPECT_NEAR(doppler->measured_range_rate_mps, 1200.0 * kSpeedOfLight / code->frequency_hz, 1e-9);
  GnssObservation sbas = o;
  sbas.sat = SatelliteId{GnssSystem::sbas, 20};
  CodeMeasurement sbas_code = *code;
  sbas_code.sat = sbas.sat;
  EXPECT_FALSE(make_pseudorange_term(sbas_code, *s, atm, 1.0));
  // TDCP needs the same signal with phases at both epochs.
  GnssObservation o0 = o, o1 = o;
  o0.carrier_phase_cycles = 1000.0;
  o1.carrier_phase_cycles = 1010.5;
  const std::optional<TdcpTerm> tdcp = make_tdcp_term(o0, *s, o1, *s, 1e-5);
  ASSERT_TRUE(tdcp);
  EXPECT_NEAR(tdcp->phase_difference_m, 10.5 * kSpeedOfLight / code->frequency_hz, 1e-9);
  o1.code = {'7', 'I'};
  EXPECT_FALSE(make_tdcp_term(o0, *s, o1, *s, 1e-5));
}

// ---- noise ----

TEST(GnssNoise, ElevationAndCn0Models) {
  NoiseOptions o;
  const double zenith = kPi / 2.0, thirty = kPi / 6.0;
  const double a2 = o.code_a_m * o.code_a_m, b2 = o.code_b_m * o.code_b_m;
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, zenith, kNaN), a2 + b2,
              1e-12);
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, thirty, 45.0),
              a2 + 4.0 * b2, 1e-12);
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::glonass, zenith, kNaN),
              1.5 * 1.5 * (a2 + b2), 1e-12);
  EXPECT_NEAR(measurement_variance(o, Observable::phase, GnssSystem::gps, zenith, kNaN),
              2.0 * 0.003 * 0.003, 1e-15);
  o.model = VarianceModel::cn0;
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, thirty, 50.0), a2 + b2,
              1e-12);
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, thirty, 55.0), a2 + b2,
              1e-12);
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, thirty, 40.0),
              a2 + 10.0 * b2, 1e-9);
  // Without C/N0 the elevation model stands in.
  EXPECT_NEAR(measurement_variance(o, Observable::code, GnssSystem::gps, thirty, kNaN),
              a2 + 4.0 * b2, 1e-12);
}

// ---- masks and chi-square ----

TEST(GnssIntegrity, MasksCountPerReason) {
  const MaskOptions o;
  MaskCounts counts;
  const double deg = kPi / 180.0;
  counts.add(apply_mask(o, 45.0, 40.0 * deg));
  counts.add(apply_mask(o, 34.9, 40.0 * deg));
  counts.add(apply_mask(o, 20.0, 5.0 * deg));  // both: C/N0 counts
  counts.add(apply_mask(o, 40.0, 14.9 * deg));
  counts.add(apply_mask(o, kNaN, 60.0 * deg));
  EXPECT_EQ(counts.passed, 2);
  EXPECT_EQ(counts.low_cn0, 2);
  EXPECT_EQ(counts.low_elevation, 1);
  EXPECT_EQ(counts.rejected(), 3);
  MaskOptions strict;
  strict.reject_unknown_cn0 = true;
  EXPECT_EQ(apply_mask(strict, kNaN, 60.0 * deg), MaskResult::low_cn0);
}

TEST(GnssIntegrity, ChiSquareQuantilesMatchTables) {
  struct Known {
    double p;
    int dof;
    double value;
  };
  for (const Known& k :
       {Known{0.99, 1, 6.6349}, Known{0.99, 3, 11.3449}, Known{0.95, 1, 3.8415},
        Known{0.95, 2, 5.9915}, Known{0.999, 4, 18.4668}, Known{0.99, 10, 23.2093},
        Known{0.95, 100, 124.3421}, Known{0.01, 5, 0.5543}, Known{0.5, 2, 1.3863}}) {
    EXPECT_NEAR(chi_square_quantile(k.p, k.dof), k.value, 1e-4) << k.p << " " << k.dof;
    EXPECT_NEAR(chi_square_cdf(chi_square_quantile(k.p, k.dof), k.dof), k.p, 1e-10);
  }
  EXPECT_THROW(chi_square_quantile(1.0, 3), Error);
  EXPECT_THROW(chi_square_quantile(0.9, 0), Error);
  ChiSquareThresholds table(0.99);
  EXPECT_NEAR(table(3), 11.3449, 1e-4);
  EXPECT_NEAR(table(1), 6.6349, 1e-4);
  EXPECT_TRUE(std::isinf(table(0)));
}

TEST(GnssIntegrity, ChiSquareGateUsesThePriorAndTheNoise) {
  Eigen::MatrixXd H(2, 3);
  H << 1, 0, 0, 0, 1, 1;
  const Eigen::MatrixXd P = Eigen::Vector3d(4.0, 1.0, 2.0).asDiagonal();
  const Eigen::MatrixXd V = Eigen::Vector2d(1.0, 1.0).asDiagonal();
  // S = H P H^T + V = diag(5, 4): r = (5, 4) gives 25/5 + 16/4 = 9 < chi2(0.99, 2) = 9.21.
  Eigen::VectorXd r(2);
  r << 5.0, 4.0;
  GateResult g = chi_square_gate(r, H, P, V, 0.99);
  EXPECT_NEAR(g.statistic, 9.0, 1e-12);
  EXPECT_NEAR(g.threshold, 9.2103, 1e-4);
  EXPECT_EQ(g.dof, 2);
  EXPECT_TRUE(g.passed);
  r << 5.0, 4.5;
  g = chi_square_gate(r, H, P, V, 0.99);
  EXPECT_FALSE(g.passed);
  // A covariance that is not positive definite never passes.
  EXPECT_FALSE(chi_square_gate(r, Eigen::MatrixXd::Zero(2, 2), 0.99).passed);
  EXPECT_TRUE(chi_square_gate(Eigen::VectorXd(), Eigen::MatrixXd(), 0.99).passed);
}

// ---- cycle slips ----

// A smooth constructed track: range(t) = r0 + rate t + 0.5 acc t^2, phase = range/lambda + N,
// Doppler = -d range/dt / lambda. Geometry-free moves by a slow ionosphere.
struct SignalTrack {
  SatelliteId sat;
  std::array<char, 2> code;
  double frequency_hz;
  double r0, rate, acc;
  double ambiguity = 0.0;
  double iono_l1_rate = 0.002;  // m/s of L1 delay

  double lambda() const { return kSpeedOfLight / frequency_hz; }
  double iono(double t) const {
    const double s = rtk::kFrequencyL1 / frequency_hz;
    return iono_l1_rate * t * s * s;
  }
  GnssObservation at(double t) const {
    GnssObservation o;
    o.sat = sat;
    o.code = code;
    o.frequency_hz = frequency_hz;
    const double range = r0 + rate * t + 0.5 * acc * t * t - iono(t);
    o.carrier_phase_cycles = range / lambda() + ambiguity;
    o.doppler_hz =
        -(rate + acc * t - iono_l1_rate * std::pow(rtk::kFrequencyL1 / frequency_hz, 2)) / lambda();
    o.pseudorange_m = range;
    o.cn0_dbhz = 45.0;
    return o;
  }
};

std::vector<SignalTrack> constructed_tracks() {
  const double f1 = rtk::kFrequencyL1, f2 = 1.22760e9;
  std::vector<SignalTrack> tracks;
  for (int prn = 1; prn <= 4; ++prn) {
    const SatelliteId sat{GnssSystem::gps, static_cast<std::uint8_t>(prn)};
    const double r0 = 2.0e7 + 1e6 * prn, rate = -600.0 + 350.0 * prn, acc = 0.1 * prn;
    tracks.push_back(SignalTrack{sat, {'1', 'C'}, f1, r0, rate, acc, 1000.0 * prn});
    tracks.push_back(SignalTrack{sat, {'2', 'W'}, f2, r0, rate, acc, -700.0 * prn});
  }
  return tracks;
}

GnssEpoch epoch_at(const std::vector<SignalTrack>& tracks, Time t0, double t) {
  GnssEpoch e;
  e.t = t0.add_seconds(t);
  for (const SignalTrack& s : tracks) e.observations.push_back(s.at(t));
  return e;
}

TEST(GnssCycleSlips, ContinuousTracksStayContinuous) {
  const auto tracks = constructed_tracks();
  const Time t0 = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 0);
  CycleSlipDetector detector;
  SlipReport first = detector.update(epoch_at(tracks, t0, 0.0));
  EXPECT_EQ(first.new_tracks, 8);
  for (int k = 1; k <= 5; ++k) {
    const SlipReport r = detector.update(epoch_at(tracks, t0, k));
    EXPECT_EQ(r.continuous, 8) << k;
    EXPECT_FALSE(r.clock_jump);
    for (const TrackReport& tr : r.tracks) {
      EXPECT_LT(std::abs(tr.doppler_discrepancy_cycles), 1e-3);
      if (tr.code[0] == '2') {
        EXPECT_LT(std::abs(tr.geometry_free_jump_m), 0.01);
      }
      EXPECT_TRUE(r.is_continuous(tr.sat, tr.code));
    }
  }
}

TEST(GnssCycleSlips, DopplerGeometryFreeAndLliDetectSlips) {
  auto tracks = constructed_tracks();
  const Time t0 = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 0);
  CycleSlipDetector detector;
  detector.update(epoch_at(tracks, t0, 0.0));
  detector.update(epoch_at(tracks, t0, 1.0));
  // A 2-cycle slip on G01 L2 only.
  tracks[1].ambiguity += 2.0;
  SlipReport r = detector.update(epoch_at(tracks, t0, 2.0));
  const SatelliteId g1{GnssSystem::gps, 1};
  ASSERT_NE(r.find(g1, {'2', 'W'}), nullptr);
  EXPECT_EQ(r.find(g1, {'2', 'W'})->status, TrackStatus::slipped);
  EXPECT_TRUE(r.find(g1, {'2', 'W'})->causes & kSlipDoppler);
  EXPECT_TRUE(r.find(g1, {'2', 'W'})->causes & kSlipGeometryFree);
  // The pair's jump belongs to L2: the Doppler test cleared L1.
  EXPECT_TRUE(r.is_continuous(g1, {'1', 'C'}));
  EXPECT_EQ(r.slipped, 1);
  // The next epoch is continuous again from the new reference.
  r = detector.update(epoch_at(tracks, t0, 3.0));
  EXPECT_EQ(r.continuous, 8);

  // Without Doppler only the geometry-free test sees a slip of one band.
  CycleSlipOptions no_doppler;
  no_doppler.use_doppler = false;
  CycleSlipDetector gf(no_doppler);
  gf.update(epoch_at(tracks, t0, 4.0));
  tracks[3].ambiguity += 1.0;  // G02 L2: 1 cycle = 0.244 m in the geometry-free combination
  r = gf.update(epoch_at(tracks, t0, 5.0));
  EXPECT_EQ(r.find(SatelliteId{GnssSystem::gps, 2}, {'2', 'W'})->status, TrackStatus::slipped);
  EXPECT_EQ(r.find(SatelliteId{GnssSystem::gps, 2}, {'2', 'W'})->causes, kSlipGeometryFree);
  // Without a Doppler test the primary of a lone pair cannot be cleared.
  EXPECT_FALSE(r.is_continuous(SatelliteId{GnssSystem::gps, 2}, {'1', 'C'}));

  // LLI alone.
  GnssEpoch e = epoch_at(tracks, t0, 6.0);
  e.observations[4].lli = kLliSlip;
  r = gf.update(e);
  EXPECT_EQ(r.tracks[4].status, TrackStatus::slipped);
  EXPECT_EQ(r.tracks[4].causes & kSlipLli, kSlipLli);
  // A half-cycle flag is not a slip.
  e = epoch_at(tracks, t0, 7.0);
  e.observations[4].lli = kLliHalfCycle;
  r = gf.update(e);
  EXPECT_EQ(r.tracks[4].status, TrackStatus::continuous);
}

TEST(GnssCycleSlips, SmallSlipOnASingleFrequencyTrack) {
  auto tracks = constructed_tracks();
  tracks.erase(tracks.begin() + 1);  // G01 without L2: Doppler is the only test
  const Time t0 = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 0);
  CycleSlipDetector detector;
  detector.update(epoch_at(tracks, t0, 0.0));
  tracks[0].ambiguity -= 1.0;
  const SlipReport r = detector.update(epoch_at(tracks, t0, 1.0));
  EXPECT_EQ(r.tracks[0].status, TrackStatus::slipped);
  EXPECT_NEAR(r.tracks[0].doppler_discrepancy_cycles, -1.0, 1e-3);
  EXPECT_EQ(r.slipped, 1);
}

TEST(GnssCycleSlips, ReceiverClockJumpIsNotASlip) {
  auto tracks = constructed_tracks();
  const Time t0 = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 0);
  CycleSlipDetector detector;
  detector.update(epoch_at(tracks, t0, 0.0));
  // The receiver clock steps by 1 ms with the tags on the grid: every phase moves by
  // (c - range rate) * 1 ms, Doppler does not.
  GnssEpoch e = epoch_at(tracks, t0, 1.0);
  for (size_t i = 0; i < e.observations.size(); ++i) {
    GnssObservation& o = e.observations[i];
    const double rate = -o.doppler_hz * tracks[i].lambda();
    o.carrier_phase_cycles += (kSpeedOfLight - rate) * 1e-3 / tracks[i].lambda();
  }
  e.observations[6].carrier_phase_cycles += 3.0;  // and one real slip on G04 L1
  const SlipReport r = detector.update(e);
  EXPECT_TRUE(r.clock_jump);
  EXPECT_NEAR(r.clock_step_s, 1e-3, 1e-9);
  EXPECT_EQ(r.tracks[6].status, TrackStatus::slipped);
  EXPECT_NEAR(r.tracks[6].doppler_discrepancy_cycles, 3.0, 1e-3);
  for (size_t i = 0; i < r.tracks.size(); ++i) {
    if (i != 6 && i != 7) {
      EXPECT_EQ(r.tracks[i].status, TrackStatus::continuous) << i;
    }
  }
}

TEST(GnssCycleSlips, GapsRestartTracks) {
  const auto tracks = constructed_tracks();
  const Time t0 = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 0);
  CycleSlipOptions o;
  o.max_gap_s = 10.0;
  CycleSlipDetector detector(o);
  detector.update(epoch_at(tracks, t0, 0.0));
  SlipReport r = detector.update(epoch_at(tracks, t0, 30.0));
  EXPECT_EQ(r.new_tracks, 8);
  // Within the gap limit but beyond the Doppler interval: the geometry-free test still runs.
  r = detector.update(epoch_at(tracks, t0, 35.0));
  EXPECT_EQ(r.continuous, 8);
  EXPECT_TRUE(std::isnan(r.tracks[0].doppler_discrepancy_cycles));
  EXPECT_FALSE(std::isnan(r.tracks[1].geometry_free_jump_m));
}

}  // namespace
}  // namespace livgo::gnss
