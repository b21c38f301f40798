// The ESIKF manifold, IMU propagation and the iterated update, with numerical derivatives of
// every analytic Jacobian (boxminus correction, propagation F).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <functional>
#include <random>

#include "core/lie.hpp"
#include "estimator/esikf/imu_initializer.hpp"
#include "estimator/esikf/imu_propagation.hpp"
#include "estimator/esikf/iterated_update.hpp"
#include "estimator/esikf/state.hpp"
#include "tests/estimator/esikf_test_support.hpp"

namespace livgo::esikf {
namespace {

State random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  auto vec = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(n(rng), n(rng), n(rng)) * s; };
  State x;
  x.R = so3::exp(vec(1.0));
  x.p = vec(5.0);
  x.v = vec(2.0);
  x.gyro_bias = vec(0.01);
  x.accel_bias = vec(0.1);
  x.gravity = so3::exp(vec(0.1)) * Eigen::Vector3d(0, 0, -9.81);
  x.inverse_exposure = 1.2;
  x.clock_bias_m << 10.0, -3.0, 5.0, 7.0;
  x.clock_drift_mps = 0.4;
  return x;
}

ErrorVector random_error(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  ErrorVector d;
  for (int i = 0; i < idx::dim; ++i) d[i] = n(rng);
  return d;
}

TEST(EsikfState, BoxplusBoxminusRoundTrip) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const State x = random_state(rng);
    const ErrorVector d = random_error(rng, 0.3);
    const State y = boxplus(x, d);
    EXPECT_TRUE(is_valid(y));
    EXPECT_LT((boxminus(y, x) - d).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT(boxminus(x, x).norm(), 1e-12);
    EXPECT_NEAR(y.gravity.norm(), x.gravity.norm(), 1e-9);
  }
}

TEST(EsikfState, S2BasisIsOrthonormalTangent) {
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0, 0, -9.81), Eigen::Vector3d(9.81, 0, 0),
                                  Eigen::Vector3d(1, 2, -9)}) {
    const auto B = s2_basis(g);
    EXPECT_LT((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_LT((g.transpose() * B).norm(), 1e-12);
  }
}

TEST(EsikfState, BoxminusJacobianMatchesNumerical) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const State x0 = random_state(rng);
    const State x = boxplus(x0, random_error(rng, 0.2));
    const Covariance J = boxminus_jacobian(x, x0);
    Covariance numeric;
    const double h = 1e-6;
    for (int j = 0; j < idx::dim; ++j) {
      ErrorVector e = ErrorVector::Zero();
      e[j] = h;
      numeric.col(j) = (boxminus(boxplus(x, e), x0) - boxminus(boxplus(x, -e), x0)) / (2 * h);
    }
    EXPECT_LT((J - numeric).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\n"
                                                          << J - numeric;
  }
}

TEST(ImuPropagation, TransitionMatchesNumerical) {
  std::mt19937 rng(3);
  const ProcessNoise noise;
  for (int trial = 0; trial < 20; ++trial) {
    const State x = random_state(rng);
    const Eigen::Vector3d gyro(0.3, -0.2, 0.5), accel(0.5, 0.2, 9.9);
    const double dt = 0.005 * (1 + trial % 4);
    const ImuTransition t = imu_transition(x, gyro, accel, dt, noise);
    const State y = integrate_imu(x, gyro, accel, dt);
    Covariance numeric;
    const double h = 1e-6;
    for (int j = 0; j < idx::dim; ++j) {
      ErrorVector e = ErrorVector::Zero();
      e[j] = h;
      const State yp = integrate_imu(boxplus(x, e), gyro, accel, dt);
      const State ym = integrate_imu(boxplus(x, -e), gyro, accel, dt);
      numeric.col(j) = (boxminus(yp, y) - boxminus(ym, y)) / (2 * h);
    }
    EXPECT_LT((t.F - numeric).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\n"
                                                            << t.F - numeric;
  }
}

TEST(ImuPropagation, ProcessNoiseIsSymmetricPositiveSemidefinite) {
  const State x;
  const ImuTransition t = imu_transition(x, Eigen::Vector3d(0.1, 0, 0),
                                         Eigen::Vector3d(0, 0, 9.81), 0.005, ProcessNoise{});
  EXPECT_LT((t.Q - t.Q.transpose()).norm(), 1e-18);
  const Eigen::SelfAdjointEigenSolver<Covariance> eig(t.Q);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-20);
}

TEST(ImuPropagation, StaticImuStaysPut) {
  // Specific force exactly opposite gravity, no rotation: 10 s at 200 Hz must not move.
  State x;
  Covariance P = Covariance::Identity() * 1e-4;
  ImuSample a{Time::from_ns(0), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)};
  for (int i = 1; i <= 2000; ++i) {
    ImuSample b = a;
    b.t = Time::from_ns(i * 5000000LL);
    propagate(x, P, a, b, ProcessNoise{});
    a = b;
  }
  EXPECT_LT(x.p.norm(), 1e-9);
  EXPECT_LT(x.v.norm(), 1e-9);
  EXPECT_NEAR(diff_seconds(x.t, Time()), 10.0, 1e-9);
  // Uncertainty grows with time but stays finite.
  EXPECT_GT(P(idx::pos, idx::pos), 1e-4);
  EXPECT_TRUE(P.allFinite());
}

TEST(ImuPropagation, ConstantRotationIntegratesExactly) {
  State x;
  x.gravity = Eigen::Vector3d(0, 0, -9.81);
  const Eigen::Vector3d w(0.0, 0.0, 0.5);
  State y = x;
  for (int i = 0; i < 200; ++i) y = integrate_imu(y, w, Eigen::Vector3d(0, 0, 9.81), 0.01);
  EXPECT_LT((so3::log(y.R) - w * 2.0).norm(), 1e-9);
}

// A linear measurement of the position: the iterated update must equal the Kalman filter.
using test::PositionModel;

TEST(IteratedUpdate, LinearPositionMatchesKalman) {
  State x;
  x.p = Eigen::Vector3d(1, 2, 3);
  Covariance P = Covariance::Identity() * 0.5;
  P(idx::pos, idx::vel) = P(idx::vel, idx::pos) = 0.2;  // correlation moves velocity too
  const Eigen::Vector3d z(1.5, 1.0, 3.2);
  PositionModel model(z, 0.25);
  const State prior = x;
  const Covariance prior_P = P;
  const UpdateResult r = iterated_update(x, P, model, IteratedUpdateOptions{});
  ASSERT_TRUE(r.applied);
  EXPECT_TRUE(r.converged);
  // Closed form: K = P H^T (H P H^T + R)^-1.
  Eigen::Matrix<double, 3, idx::dim> H = Eigen::Matrix<double, 3, idx::dim>::Zero();
  H.block<3, 3>(0, idx::pos).setIdentity();
  const Eigen::Matrix3d S = H * prior_P * H.transpose() + 0.25 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, idx::dim, 3> K = prior_P * H.transpose() * S.inverse();
  const ErrorVector dx = K * (z - prior.p);
  EXPECT_LT((x.p - (prior.p + dx.segment<3>(idx::pos))).norm(), 1e-9);
  EXPECT_LT((x.v - (prior.v + dx.segment<3>(idx::vel))).norm(), 1e-9);
  const Covariance P_expected = (Covariance::Identity() - K * H) * prior_P;
  EXPECT_LT((P - P_expected).norm(), 1e-9);
}

// Many copies of the same measurement exercise the information form; it must agree with the
// covariance form on the equivalent single measurement of variance var / n.
class RepeatedPositionModel : public MeasurementModel {
 public:
  RepeatedPositionModel(Eigen::Vector3d z, double var, int copies)
      : z_(z), var_(var), copies_(copies) {}
  bool linearize(const State& x, bool, Linearization& out) override {
    out.columns = {idx::pos, idx::pos + 1, idx::pos + 2};
    out.residual.resize(3 * copies_);
    out.jacobian.resize(3 * copies_, 3);
    out.variance = Eigen::VectorXd::Constant(3 * copies_, var_);
    for (int c = 0; c < copies_; ++c) {
      out.residual.segment<3>(3 * c) = z_ - x.p;
      out.jacobian.block<3, 3>(3 * c, 0).setIdentity();
    }
    return true;
  }

 private:
  Eigen::Vector3d z_;
  double var_;
  int copies_;
};

TEST(IteratedUpdate, InformationFormAgreesWithCovarianceForm) {
  const Eigen::Vector3d z(0.3, -0.2, 0.1);
  State a, b;
  Covariance Pa = Covariance::Identity() * 0.1, Pb = Pa;
  RepeatedPositionModel many(z, 0.5, 20);  // 60 rows > 23: information form
  PositionModel one(z, 0.5 / 20);          // 3 rows: covariance form
  iterated_update(a, Pa, many, IteratedUpdateOptions{});
  iterated_update(b, Pb, one, IteratedUpdateOptions{});
  EXPECT_LT((a.p - b.p).norm(), 1e-9);
  EXPECT_LT((Pa - Pb).norm(), 1e-9);
}

// Position measured strongly in z and weakly in x (a flat floor whose plane fits are slightly
// tilted): below min_information, or below 3 times the rows' expected noise information when
// that is given, the weak direction must be left to the prior.
class WeakDirectionModel : public MeasurementModel {
 public:
  WeakDirectionModel(double floor, double x_noise) : floor_(floor), x_noise_(x_noise) {}
  bool linearize(const State& x, bool, Linearization& out) override {
    out.columns = {idx::pos, idx::pos + 1, idx::pos + 2};
    out.residual.resize(2);
    out.jacobian = Eigen::MatrixXd::Zero(2, 3);
    out.variance.resize(2);
    out.jacobian(0, 2) = 1.0;  // z = 0.5, information 1e4
    out.residual[0] = 0.5 - x.p.z();
    out.variance[0] = 1e-4;
    out.jacobian(1, 0) = 1.0;  // x = 2, information 10
    out.residual[1] = 2.0 - x.p.x();
    out.variance[1] = 0.1;
    out.min_information = floor_;
    if (x_noise_ > 0.0) {
      out.noise_information = Eigen::MatrixXd::Zero(3, 3);
      out.noise_information(0, 0) = x_noise_;
      out.noise_information(2, 2) = 50.0;  // z's 1e4 is far above 3 x 50
      out.noise_information_factor = 3.0;
    }
    return true;
  }
  double floor_, x_noise_;
};

// WeakDirectionModel with its linearisation edited (freeze, held directions) by `edit`.
class EditedWeakDirectionModel : public MeasurementModel {
 public:
  EditedWeakDirectionModel(WeakDirectionModel& model, std::function<void(Linearization&)> edit)
      : model_(model), edit_(std::move(edit)) {}
  bool linearize(const State& s, bool reassociate, Linearization& out) override {
    const bool ok = model_.linearize(s, reassociate, out);
    edit_(out);
    return ok;
  }

 private:
  WeakDirectionModel& model_;
  std::function<void(Linearization&)> edit_;
};

TEST(IteratedUpdate, WeakDirectionsAreLeftToThePrior) {
  struct Case {
    double floor, x_noise;
    int dropped;  // x dropped when > 0
  };
  // No floor; floor 100 (drops x's 10 and y's 0); noise 2 (x's floor 6: kept), noise 5 (15:
  // dropped; y has neither information nor noise, so its floor is 0 and it stays, empty).
  for (const Case c : {Case{0.0, 0.0, 0}, Case{100.0, 0.0, 2}, Case{0.0, 2.0, 0},
                       Case{0.0, 5.0, 1}}) {
    State x;
    Covariance P = Covariance::Identity();
    WeakDirectionModel model(c.floor, c.x_noise);
    const UpdateResult r = iterated_update(x, P, model, IteratedUpdateOptions{});
    ASSERT_TRUE(r.applied);
    EXPECT_NEAR(x.p.z(), 0.5, 1e-3);
    // The information reported for the degeneracy measure is the model's, weak part included.
    EXPECT_NEAR(r.information(idx::pos, idx::pos), 10.0, 1e-9);
    EXPECT_EQ(r.dropped_directions, c.dropped) << c.floor << " " << c.x_noise;
    if (c.dropped > 0) {
      EXPECT_NEAR(x.p.x(), 0.0, 1e-12);
      EXPECT_NEAR(P(idx::pos, idx::pos), 1.0, 1e-12);
    } else {
      EXPECT_NEAR(x.p.x(), 2.0 * 10.0 / 11.0, 1e-6);
      EXPECT_LT(P(idx::pos, idx::pos), 0.1);
    }
  }
}

// Frozen weak motion: x is dropped (information 10 < floor 100), and the prior correlates
// p_x, v_x and the accelerometer bias's x with p_z, which the rows observe. Without the
// freeze the z correction reaches them through those cross-covariances; frozen, they keep the
// prior (Schmidt-Kalman), and the covariance is the Joseph form of the gain with their rows
// zeroed: never below the optimal posterior, and unchanged along the frozen directions.
TEST(IteratedUpdate, FrozenWeakMotionIsASchmidtUpdate) {
  Covariance P0 = Covariance::Identity();
  P0(idx::pos, idx::pos + 2) = P0(idx::pos + 2, idx::pos) = 0.5;
  P0(idx::vel, idx::pos + 2) = P0(idx::pos + 2, idx::vel) = 0.3;
  P0(idx::accel_bias, idx::pos + 2) = P0(idx::pos + 2, idx::accel_bias) = 0.2;
  using F = WeakMotionFreeze;
  for (const F freeze : {F::off, F::position_velocity, F::with_accel_bias}) {
    State x;
    Covariance P = P0;
    WeakDirectionModel model(100.0, 0.0);
    EditedWeakDirectionModel frozen(model, [&](Linearization& l) { l.freeze_weak_motion = freeze; });
    const UpdateResult r = iterated_update(x, P, frozen, IteratedUpdateOptions{});
    ASSERT_TRUE(r.applied);
    EXPECT_NEAR(x.p.z(), 0.5, 1e-3);
    // Brute force over the kept row (z): K = P H^T (H P H^T + v)^-1, K_s = S K.
    Eigen::Matrix<double, 1, idx::dim> H = Eigen::Matrix<double, 1, idx::dim>::Zero();
    H(0, idx::pos + 2) = 1.0;
    const double v = 1e-4;
    const double s = (H * P0 * H.transpose())(0, 0) + v;
    const ErrorVector K = P0 * H.transpose() / s;
    ErrorVector Ks = K;
    const bool frozen_motion = freeze != F::off;
    const bool frozen_bias = freeze == F::with_accel_bias;
    if (frozen_motion) Ks[idx::pos] = Ks[idx::vel] = 0.0;  // the frozen direction is G's x
    if (frozen_bias) Ks[idx::accel_bias] = 0.0;            // R = I: the body's x
    const int f = static_cast<int>(freeze);  // for the messages
    const Covariance IKH = Covariance::Identity() - Ks * H;
    const Covariance expected = IKH * P0 * IKH.transpose() + v * Ks * Ks.transpose();
    EXPECT_LT((P - expected).norm(), 1e-6) << f;
    const double innovation = 0.5;  // z measured 0.5, prior 0
    EXPECT_NEAR(x.p.x(), Ks[idx::pos] * innovation, 1e-6) << f;
    EXPECT_NEAR(x.v.x(), Ks[idx::vel] * innovation, 1e-6) << f;
    EXPECT_NEAR(x.accel_bias.x(), Ks[idx::accel_bias] * innovation, 1e-6) << f;
    EXPECT_EQ(x.accel_bias.x() == 0.0, frozen_bias) << f;
    if (frozen_motion) {
      EXPECT_NEAR(x.p.x(), 0.0, 1e-12);
      EXPECT_NEAR(x.v.x(), 0.0, 1e-12);
      EXPECT_NEAR(P(idx::pos, idx::pos), P0(idx::pos, idx::pos), 1e-12);
      EXPECT_NEAR(P(idx::vel, idx::vel), P0(idx::vel, idx::vel), 1e-12);
      // Not below the optimal posterior (what the unfrozen update gives).
      const Covariance optimal = (Covariance::Identity() - K * H) * P0;
      const Eigen::SelfAdjointEigenSolver<Covariance> eig(P - optimal);
      EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9);
    } else {
      EXPECT_GT(std::abs(x.v.x()), 0.1);  // the cross-covariance moved it
    }
  }
}

// With the map offset among the columns the rows see p - m: a weak direction is one of p - m,
// and the freeze holds p, v and m along it; the directions that move p and m together (no row
// sees them) are not weak positions. Rows: z of p - m (kept), x of p - m (information 10,
// below the floor of 100: dropped, frozen); y of p - m has no row: dropped, frozen too.
TEST(IteratedUpdate, FrozenWeakMotionOfAMapRelativeModelHoldsTheOffsetToo) {
  Covariance P0 = Covariance::Identity();
  P0(idx::vel, idx::pos + 2) = P0(idx::pos + 2, idx::vel) = 0.3;
  P0(idx::map_offset, idx::pos + 2) = P0(idx::pos + 2, idx::map_offset) = 0.2;
  P0(idx::pos + 1, idx::pos + 2) = P0(idx::pos + 2, idx::pos + 1) = 0.25;
  P0(idx::map_offset + 2, idx::pos) = P0(idx::pos, idx::map_offset + 2) = 0.1;
  // WeakDirectionModel's rows on p - m.
  class RelativeModel : public MeasurementModel {
   public:
    bool linearize(const State& x, bool, Linearization& out) override {
      out.columns = {idx::pos, idx::pos + 1, idx::pos + 2,
                     idx::map_offset, idx::map_offset + 1, idx::map_offset + 2};
      const Eigen::Vector3d rel = x.p - x.map_offset;
      out.residual.resize(2);
      out.jacobian = Eigen::MatrixXd::Zero(2, 6);
      out.variance.resize(2);
      out.jacobian(0, 2) = 1.0;
      out.jacobian(0, 5) = -1.0;
      out.residual[0] = 0.5 - rel.z();
      out.variance[0] = 1e-4;
      out.jacobian(1, 0) = 1.0;
      out.jacobian(1, 3) = -1.0;
      out.residual[1] = 2.0 - rel.x();
      out.variance[1] = 0.1;
      out.min_information = 100.0;
      out.column_scale = Eigen::VectorXd::Constant(6, std::sqrt(2.0));  // as PointToPlaneModel
      out.freeze_weak_motion = WeakMotionFreeze::position_velocity;
      return true;
    }
  };
  State x;
  Covariance P = P0;
  RelativeModel relative;
  const UpdateResult r = iterated_update(x, P, relative, IteratedUpdateOptions{});
  ASSERT_TRUE(r.applied);
  EXPECT_NEAR(x.p.z() - x.map_offset.z(), 0.5, 1e-3);
  Eigen::Matrix<double, 1, idx::dim> H = Eigen::Matrix<double, 1, idx::dim>::Zero();
  H(0, idx::pos + 2) = 1.0;
  H(0, idx::map_offset + 2) = -1.0;
  const double v = 1e-4;
  const ErrorVector K = P0 * H.transpose() / ((H * P0 * H.transpose())(0, 0) + v);
  ErrorVector Ks = K;
  for (const int i : {idx::pos, idx::pos + 1, idx::vel, idx::vel + 1, idx::map_offset,
                      idx::map_offset + 1}) {
    Ks[i] = 0.0;
  }
  const Covariance IKH = Covariance::Identity() - Ks * H;
  const Covariance expected = IKH * P0 * IKH.transpose() + v * Ks * Ks.transpose();
  EXPECT_LT((P - expected).norm(), 1e-6);
  EXPECT_NEAR(x.p.x(), 0.0, 1e-12);
  EXPECT_NEAR(x.p.y(), 0.0, 1e-12);
  EXPECT_NEAR(x.map_offset.x(), 0.0, 1e-12);
  EXPECT_NEAR(x.v.x(), 0.0, 1e-12);
  // Unfrozen, the correlations would have moved them.
  EXPECT_GT(std::abs(K[idx::vel]), 0.1);
  EXPECT_GT(std::abs(K[idx::pos + 1]), 0.1);
  EXPECT_GT(std::abs(K[idx::map_offset]), 0.05);
  // z is not frozen: p and m move there.
  EXPECT_NEAR(x.p.z(), Ks[idx::pos + 2] * 0.5, 1e-6);
  EXPECT_NEAR(x.map_offset.z(), Ks[idx::map_offset + 2] * 0.5, 1e-6);
  EXPECT_NEAR(x.p.x(), Ks[idx::pos] * 0.5, 1e-12);
}

// Held accelerometer-bias directions (Linearization::held_accel_bias) are Schmidt states too,
// also where they overlap the weak direction's frozen bias: here both hold the body's x, and
// the projector must count it once (summed outer products would give it gain -K).
TEST(IteratedUpdate, HeldAccelBiasIsASchmidtUpdate) {
  Covariance P0 = Covariance::Identity();
  for (int a = 0; a < 3; ++a) {
    P0(idx::accel_bias + a, idx::pos + 2) = P0(idx::pos + 2, idx::accel_bias + a) = 0.2 + 0.1 * a;
  }
  for (const bool with_weak_freeze : {false, true}) {
    State x;
    Covariance P = P0;
    WeakDirectionModel model(100.0, 0.0);
    EditedWeakDirectionModel held(model, [&](Linearization& l) {
      l.freeze_weak_motion = with_weak_freeze ? WeakMotionFreeze::with_accel_bias : WeakMotionFreeze::off;
      l.held_accel_bias = Eigen::Matrix<double, 3, 2>::Identity();  // body x and y
    });
    const UpdateResult r = iterated_update(x, P, held, IteratedUpdateOptions{});
    ASSERT_TRUE(r.applied);
    Eigen::Matrix<double, 1, idx::dim> H = Eigen::Matrix<double, 1, idx::dim>::Zero();
    H(0, idx::pos + 2) = 1.0;
    const double v = 1e-4;
    const ErrorVector K = P0 * H.transpose() / ((H * P0 * H.transpose())(0, 0) + v);
    ErrorVector Ks = K;
    Ks[idx::accel_bias] = Ks[idx::accel_bias + 1] = 0.0;
    if (with_weak_freeze) Ks[idx::pos] = Ks[idx::vel] = 0.0;
    const Covariance IKH = Covariance::Identity() - Ks * H;
    const Covariance expected = IKH * P0 * IKH.transpose() + v * Ks * Ks.transpose();
    EXPECT_LT((P - expected).norm(), 1e-6) << with_weak_freeze;
    const double innovation = 0.5;
    EXPECT_NEAR(x.accel_bias.x(), 0.0, 1e-12) << with_weak_freeze;
    EXPECT_NEAR(x.accel_bias.y(), 0.0, 1e-12) << with_weak_freeze;
    EXPECT_NEAR(x.accel_bias.z(), K[idx::accel_bias + 2] * innovation, 1e-6) << with_weak_freeze;
    EXPECT_GT(std::abs(x.accel_bias.z()), 0.1);  // the one bias direction not held moves
    EXPECT_NEAR(P(idx::accel_bias, idx::accel_bias), P0(idx::accel_bias, idx::accel_bias), 1e-12);
  }
  // Two rows and no weak-direction floor would take the covariance form, which has no Schmidt
  // update: the held directions must still be held.
  State x;
  Covariance P = P0;
  WeakDirectionModel model(0.0, 0.0);
  EditedWeakDirectionModel held(model, [](Linearization& l) {
    l.held_accel_bias = Eigen::Matrix<double, 3, 2>::Identity();
  });
  ASSERT_TRUE(iterated_update(x, P, held, IteratedUpdateOptions{}).applied);
  EXPECT_EQ(x.accel_bias.x(), 0.0);
  EXPECT_EQ(x.accel_bias.y(), 0.0);
  EXPECT_GT(std::abs(x.accel_bias.z()), 0.1);
  EXPECT_NEAR(P(idx::accel_bias + 1, idx::accel_bias + 1), 1.0, 1e-12);
  // The weak direction's bias (body x) off the held plane (y, z): their span is every axis.
  State y;
  Covariance Py = P0;
  WeakDirectionModel floored(100.0, 0.0);
  EditedWeakDirectionModel off_plane(floored, [](Linearization& l) {
    l.freeze_weak_motion = WeakMotionFreeze::with_accel_bias;
    l.held_accel_bias = Eigen::Matrix<double, 3, 2>::Zero();
    l.held_accel_bias(1, 0) = l.held_accel_bias(2, 1) = 1.0;
  });
  ASSERT_TRUE(iterated_update(y, Py, off_plane, IteratedUpdateOptions{}).applied);
  EXPECT_EQ(y.accel_bias, Eigen::Vector3d::Zero());
  EXPECT_NEAR(y.p.z(), 0.5, 1e-3);  // the kept row still applies
}

// Rows in groups that share an error (points on one fitted plane): the update must equal the
// Kalman update with the rows' full covariance V + U Sigma U^T, also when Sigma is singular
// (a plane's covariance is), and some rows have no group.
class SharedErrorModel : public MeasurementModel {
 public:
  explicit SharedErrorModel(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    const int rows = 40;
    H_.resize(rows, 6);
    z_.resize(rows);
    variance_.resize(rows);
    U_.resize(rows, 6);
    group_.resize(rows);
    for (int i = 0; i < rows; ++i) {
      for (int c = 0; c < 6; ++c) H_(i, c) = n(rng);
      for (int c = 0; c < 6; ++c) U_(i, c) = n(rng);
      z_[i] = n(rng);
      variance_[i] = 0.01 * (1.0 + std::abs(n(rng)));
      group_[i] = i % 4 - 1;  // -1 (own noise only), 0, 1, 2
    }
    for (int g = 0; g < 3; ++g) {
      Eigen::Matrix<double, 6, 6> L;
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) L(a, b) = n(rng);
      L.col(5).setZero();  // rank 5: singular, as a plane's [normal; centre] covariance
      sigma_.push_back(0.05 * L * L.transpose());
    }
  }
  bool linearize(const State& x, bool, Linearization& out) override {
    out.columns = {idx::pos, idx::pos + 1, idx::pos + 2, idx::vel, idx::vel + 1, idx::vel + 2};
    Eigen::Matrix<double, 6, 1> s;
    s << x.p, x.v;
    out.residual = z_ - H_ * s;
    out.jacobian = H_;
    out.variance = variance_;
    out.shared_group = group_;
    out.shared_sensitivity = U_;
    out.shared_covariance = sigma_;
    return true;
  }
  // The rows' covariance with the shared errors, dense.
  Eigen::MatrixXd full_covariance() const {
    Eigen::MatrixXd R = variance_.asDiagonal();
    for (int i = 0; i < H_.rows(); ++i)
      for (int j = 0; j < H_.rows(); ++j)
        if (group_[i] >= 0 && group_[i] == group_[j])
          R(i, j) += (U_.row(i) * sigma_[group_[i]] * U_.row(j).transpose())(0, 0);
    return R;
  }
  Eigen::MatrixXd H_;
  Eigen::VectorXd z_, variance_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> U_;
  std::vector<int> group_;
  std::vector<Eigen::Matrix<double, 6, 6>> sigma_;
};

TEST(IteratedUpdate, SharedErrorsGiveTheUpdateWithTheFullRowCovariance) {
  std::mt19937 rng(11);
  SharedErrorModel model(rng);
  State x;
  x.p = Eigen::Vector3d(0.1, -0.2, 0.3);
  Covariance P = Covariance::Identity() * 0.3;
  P(idx::pos, idx::vel) = P(idx::vel, idx::pos) = 0.1;
  const State prior = x;
  const Covariance prior_P = P;
  const UpdateResult r = iterated_update(x, P, model, IteratedUpdateOptions{});
  ASSERT_TRUE(r.applied);

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(model.H_.rows(), idx::dim);
  H.middleCols<3>(idx::pos) = model.H_.leftCols<3>();
  H.middleCols<3>(idx::vel) = model.H_.rightCols<3>();
  const Eigen::MatrixXd S = H * prior_P * H.transpose() + model.full_covariance();
  const Eigen::MatrixXd K = prior_P * H.transpose() * S.inverse();
  Eigen::Matrix<double, 6, 1> s;
  s << prior.p, prior.v;
  const ErrorVector dx = K * (model.z_ - model.H_ * s);
  EXPECT_LT((x.p - (prior.p + dx.segment<3>(idx::pos))).norm(), 1e-9);
  EXPECT_LT((x.v - (prior.v + dx.segment<3>(idx::vel))).norm(), 1e-9);
  const Covariance P_expected = (Covariance::Identity() - K * H) * prior_P;
  EXPECT_LT((P - P_expected).norm(), 1e-9);
  // And the shared errors matter here: without them the posterior is tighter.
  SharedErrorModel independent = model;
  independent.group_.assign(independent.group_.size(), -1);
  State y = prior;
  Covariance Py = prior_P;
  iterated_update(y, Py, independent, IteratedUpdateOptions{});
  EXPECT_GT((P - Py).norm(), 1e-3);
}

// Ranges from beacons to three points fixed on the body: nonlinear in position and rotation,
// and (with three non-collinear points) observable in all six pose degrees of freedom.
class RangeModel : public MeasurementModel {
 public:
  RangeModel(std::vector<Eigen::Vector3d> beacons, std::vector<Eigen::Vector3d> offsets,
             const State& truth)
      : beacons_(std::move(beacons)), offsets_(std::move(offsets)) {
    for (const auto& b : beacons_) {
      for (const auto& o : offsets_) ranges_.push_back((truth.p + truth.R * o - b).norm());
    }
  }
  bool linearize(const State& x, bool, Linearization& out) override {
    const int m = static_cast<int>(ranges_.size());
    out.columns = {idx::rot, idx::rot + 1, idx::rot + 2, idx::pos, idx::pos + 1, idx::pos + 2};
    out.residual.resize(m);
    out.jacobian.resize(m, 6);
    out.variance = Eigen::VectorXd::Constant(m, 1e-4);
    int row = 0;
    for (const auto& b : beacons_) {
      for (const auto& o : offsets_) {
        const Eigen::Vector3d d = x.p + x.R * o - b;
        const Eigen::RowVector3d u = d.normalized().transpose();
        out.residual[row] = ranges_[row] - d.norm();
        out.jacobian.block<1, 3>(row, 0) = -u * x.R * hat(o);
        out.jacobian.block<1, 3>(row, 3) = u;
        ++row;
      }
    }
    return true;
  }

 private:
  std::vector<Eigen::Vector3d> beacons_;
  std::vector<Eigen::Vector3d> offsets_;
  std::vector<double> ranges_;
};

TEST(IteratedUpdate, NonlinearRangesConvergeToTruth) {
  State truth;
  truth.p = Eigen::Vector3d(2, -1, 0.5);
  truth.R = so3::exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  std::vector<Eigen::Vector3d> beacons;
  for (int i = 0; i < 15; ++i) {
    beacons.emplace_back(10 * std::cos(i * 0.7), 10 * std::sin(i * 1.3), 3 * std::cos(i));
  }
  RangeModel model(beacons, {Eigen::Vector3d(1.0, 0.5, 0.2), Eigen::Vector3d(-0.8, 0.6, 0.0),
                             Eigen::Vector3d(0.1, -0.9, 0.7)},
                   truth);
  State x;  // start at identity, 2.3 m and 0.37 rad away
  Covariance P = Covariance::Identity() * 10.0;
  IteratedUpdateOptions options;
  options.max_iterations = 20;
  const UpdateResult r = iterated_update(x, P, model, options);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((x.p - truth.p).norm(), 1e-3);
  EXPECT_LT(so3::log(truth.R.transpose() * x.R).norm(), 1e-3);
  EXPECT_GT(r.information(idx::pos, idx::pos), 0.0);
  // The posterior is much tighter than the prior on the pose, untouched elsewhere.
  EXPECT_LT(P(idx::pos, idx::pos), 1e-3);
  EXPECT_NEAR(P(idx::accel_bias, idx::accel_bias), 10.0, 1e-9);
}

// ---- consider blocks (Schmidt): the state's posterior must be the joint update's ----

// A prior over the state and a 3-dimensional consider block, correlated over the Euclidean
// columns only (position, velocity, clocks), so the manifold plays no part in the comparison.
struct JointPrior {
  Eigen::MatrixXd joint;  // (dim + 3) square
  Covariance P() const { return joint.topLeftCorner<idx::dim, idx::dim>(); }
  ConsiderBlock block() const {
    ConsiderBlock b;
    b.cross = joint.topRightCorner(idx::dim, 3);
    b.covariance = joint.bottomRightCorner(3, 3);
    return b;
  }
};

JointPrior random_joint_prior(std::mt19937& rng) {
  const std::vector<int> euclidean = {idx::pos, idx::pos + 1, idx::pos + 2, idx::vel,
                                      idx::vel + 1, idx::vel + 2, idx::clock, idx::clock + 1};
  const int n = static_cast<int>(euclidean.size()) + 3;
  std::normal_distribution<double> d(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = d(rng);
  }
  const Eigen::MatrixXd small = 0.2 * A * A.transpose() / n + 0.05 * Eigen::MatrixXd::Identity(n, n);
  JointPrior out;
  out.joint = Eigen::MatrixXd::Identity(idx::dim + 3, idx::dim + 3) * 0.3;
  std::vector<int> where = euclidean;
  for (int k = 0; k < 3; ++k) where.push_back(idx::dim + k);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) out.joint(where[i], where[j]) = small(i, j);
  }
  return out;
}

// z = p - c + noise: a displacement from the consider block c (as TDCP from its anchor),
// followed by `copies` repetitions of an absolute position (pseudoranges, or LiDAR-like
// stacks that need the information form when there is no consider row).
class DisplacementModel : public MeasurementModel {
 public:
  DisplacementModel(Eigen::Vector3d displacement, bool with_displacement, int copies)
      : z_(std::move(displacement)), with_displacement_(with_displacement), copies_(copies) {}
  bool linearize(const State& x, bool, Linearization& out) override {
    const int m = (with_displacement_ ? 3 : 0) + 3 * copies_;
    out.columns = {idx::pos, idx::pos + 1, idx::pos + 2};
    out.residual.resize(m);
    out.jacobian = Eigen::MatrixXd::Zero(m, 3);
    out.variance = Eigen::VectorXd::Constant(m, 0.04);
    out.consider_jacobian = Eigen::MatrixXd::Zero(with_displacement_ ? m : 0, 3);
    int row = 0;
    if (with_displacement_) {
      out.residual.head<3>() = z_ - x.p;  // the consider block's mean is 0
      out.jacobian.topRows<3>().setIdentity();
      out.consider_jacobian.topRows<3>() = -Eigen::Matrix3d::Identity();
      out.variance.head<3>().setConstant(1e-4);
      row = 3;
    }
    for (int c = 0; c < copies_; ++c, row += 3) {
      out.residual.segment<3>(row) = Eigen::Vector3d(0.4, -0.3, 0.2) - x.p;
      out.jacobian.middleRows<3>(row).setIdentity();
    }
    return true;
  }

 private:
  Eigen::Vector3d z_;
  bool with_displacement_;
  int copies_;
};

// The Kalman update of the joint state [x; c] with the same rows.
struct JointPosterior {
  Eigen::VectorXd dx;
  Eigen::MatrixXd P;
};
JointPosterior joint_kalman(const Eigen::MatrixXd& joint, const Eigen::MatrixXd& H,
                            const Eigen::VectorXd& r, const Eigen::VectorXd& variance) {
  Eigen::MatrixXd S = H * joint * H.transpose();
  S.diagonal() += variance;
  const Eigen::MatrixXd K = joint * H.transpose() * S.inverse();
  const Eigen::Index n = joint.rows();
  return {K * r, (Eigen::MatrixXd::Identity(n, n) - K * H) * joint};
}

TEST(IteratedUpdate, ConsiderBlockGivesTheJointUpdatesStateAndCross) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const JointPrior prior = random_joint_prior(rng);
    State x;
    Covariance P = prior.P();
    ConsiderBlock block = prior.block();
    const Eigen::Vector3d z(0.05, 0.02, -0.03);
    DisplacementModel model(z, true, 1);
    const UpdateResult u = iterated_update(x, P, model, IteratedUpdateOptions{}, &block);
    ASSERT_TRUE(u.applied);

    const int m = 6, n = idx::dim + 3;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);
    H.block<3, 3>(0, idx::pos).setIdentity();
    H.block<3, 3>(0, idx::dim) = -Eigen::Matrix3d::Identity();
    H.block<3, 3>(3, idx::pos).setIdentity();
    Eigen::VectorXd r(m), variance(m);
    r << z, 0.4, -0.3, 0.2;
    variance << Eigen::Vector3d::Constant(1e-4), Eigen::Vector3d::Constant(0.04);
    const JointPosterior expected = joint_kalman(prior.joint, H, r, variance);
    EXPECT_LT((x.p - expected.dx.segment<3>(idx::pos)).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((x.v - expected.dx.segment<3>(idx::vel)).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((P - expected.P.topLeftCorner<idx::dim, idx::dim>()).norm(), 1e-9);
    EXPECT_LT((block.cross - expected.P.topRightCorner(idx::dim, 3)).norm(), 1e-9);
    // Consider: its own covariance is not updated.
    EXPECT_TRUE(block.covariance == prior.block().covariance);
    // Held exact instead, the same rows pull the absolute position far harder.
    State x_exact;
    Covariance P_exact = prior.P();
    iterated_update(x_exact, P_exact, model, IteratedUpdateOptions{});
    const double exact_trace = P_exact.block<3, 3>(idx::pos, idx::pos).trace();
    const double consider_trace = P.block<3, 3>(idx::pos, idx::pos).trace();
    EXPECT_LT(exact_trace, 0.5 * consider_trace);
  }
}

TEST(IteratedUpdate, InformationFormCarriesTheConsiderCross) {
  std::mt19937 rng(12);
  const JointPrior prior = random_joint_prior(rng);
  State x;
  Covariance P = prior.P();
  ConsiderBlock block = prior.block();
  DisplacementModel model(Eigen::Vector3d::Zero(), false, 12);  // 36 rows > 26, no consider rows
  ASSERT_TRUE(iterated_update(x, P, model, IteratedUpdateOptions{}, &block).applied);

  // 12 copies of variance 0.04 are one of 0.04 / 12.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, idx::dim + 3);
  H.block<3, 3>(0, idx::pos).setIdentity();
  const JointPosterior expected = joint_kalman(prior.joint, H, Eigen::Vector3d(0.4, -0.3, 0.2),
                                               Eigen::Vector3d::Constant(0.04 / 12));
  EXPECT_LT((x.p - expected.dx.segment<3>(idx::pos)).norm(), 1e-9);
  EXPECT_LT((P - expected.P.topLeftCorner<idx::dim, idx::dim>()).norm(), 1e-9);
  EXPECT_LT((block.cross - expected.P.topRightCorner(idx::dim, 3)).norm(), 1e-9);
}

TEST(ImuPropagation, ConsiderCrossFollowsTheTransition) {
  std::mt19937 rng(13);
  const State x0 = random_state(rng);
  const JointPrior prior = random_joint_prior(rng);
  ImuSample a, b;
  a.t = x0.t;
  b.t = x0.t.add_seconds(0.005);
  a.gyro = b.gyro = Eigen::Vector3d(0.3, -0.2, 0.5);
  a.accel = b.accel = Eigen::Vector3d(0.5, 0.2, 9.9);
  const ProcessNoise noise;
  const ImuTransition t = imu_transition(x0, a.gyro, a.accel, 0.005, noise);
  State x = x0;
  Covariance P = prior.P();
  ConsiderBlock block = prior.block();
  propagate(x, P, a, b, noise, &block);
  EXPECT_LT((block.cross - t.F * prior.block().cross).norm(), 1e-12);
  EXPECT_TRUE(block.covariance == prior.block().covariance);
  // The state's own propagation is unchanged by the block.
  State y = x0;
  Covariance Py = prior.P();
  propagate(y, Py, a, b, noise);
  EXPECT_TRUE(P == Py);
}

class NothingModel : public MeasurementModel {
 public:
  bool linearize(const State&, bool, Linearization&) override { return false; }
};

TEST(IteratedUpdate, ModelWithoutMeasurementsLeavesStateAlone) {
  State x;
  x.p = Eigen::Vector3d(1, 1, 1);
  Covariance P = Covariance::Identity();
  NothingModel model;
  const UpdateResult r = iterated_update(x, P, model, IteratedUpdateOptions{});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(x.p, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(P, Covariance::Identity());
}

TEST(ImuInitializer, StaticStartFindsGravityAndGyroBias) {
  ImuInitOptions options;
  ImuInitializer init(options);
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 0.01);
  // Tilted rig: roll 0.2 rad. At rest the accelerometer reads R^T (0, 0, g).
  const Eigen::Matrix3d R = so3::exp(Eigen::Vector3d(0.2, 0.0, 0.0));
  const Eigen::Vector3d bg(0.003, -0.002, 0.001);
  std::optional<ImuInitResult> result;
  for (int i = 0; i < 400 && !result; ++i) {
    ImuSample s;
    s.t = Time::from_ns(i * 5000000LL);
    s.gyro = bg + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
    s.accel = R.transpose() * Eigen::Vector3d(0, 0, 9.81) + Eigen::Vector3d(n(rng), n(rng), n(rng));
    result = init.add(s);
  }
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->static_start);
  EXPECT_LT((result->state.gyro_bias - bg).norm(), 2e-4);
  // The initial attitude turns the measured specific force onto +z.
  const Eigen::Vector3d f = result->state.R * (R.transpose() * Eigen::Vector3d(0, 0, 9.81));
  EXPECT_LT((f.normalized() - Eigen::Vector3d::UnitZ()).norm(), 2e-3);
  EXPECT_TRUE(result->covariance.allFinite());
}

TEST(ImuInitializer, StillWindowIsStaticAtTheRigsOwnNoise) {
  // The simulator's accelerometer (0.002 m/s^2/sqrt(Hz) at 200 Hz) at rest spreads 0.049 m/s^2
  // over three axes, at the fixed 0.05 m/s^2 limit, so static or not by the draw. One a little
  // noisier (0.003: 0.073) is above it every time: told the rig's noise, the initialiser
  // calls such a window static every time.
  const ImuWhiteNoise noise{2.4e-4, 3e-3};
  const double sqrt_rate = std::sqrt(200.0);
  auto still_window = [&](unsigned seed, ImuWhiteNoise told) {
    ImuInitializer init(ImuInitOptions{}, told);
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::optional<ImuInitResult> result;
    for (int i = 0; i < 400 && !result; ++i) {
      ImuSample s;
      s.t = Time::from_ns(i * 5000000LL);
      s.gyro = Eigen::Vector3d(n(rng), n(rng), n(rng)) * noise.gyro_radps_per_sqrt_hz * sqrt_rate;
      s.accel = Eigen::Vector3d(0, 0, 9.81) +
                Eigen::Vector3d(n(rng), n(rng), n(rng)) * noise.accel_mps2_per_sqrt_hz * sqrt_rate;
      result = init.add(s);
    }
    return result;
  };
  for (unsigned seed = 0; seed < 20; ++seed) {
    const std::optional<ImuInitResult> told = still_window(seed, noise);
    ASSERT_TRUE(told);
    EXPECT_TRUE(told->static_start) << "seed " << seed << ": " << told->summary;
    const std::optional<ImuInitResult> not_told = still_window(seed, ImuWhiteNoise{});
    ASSERT_TRUE(not_told);
    EXPECT_FALSE(not_told->static_start) << "seed " << seed << ": " << not_told->summary;
  }
}

TEST(ImuInitializer, MovingStartIsDetectedAndWidensVelocity) {
  ImuInitializer init(ImuInitOptions{});
  std::optional<ImuInitResult> result;
  for (int i = 0; i < 400 && !result; ++i) {
    ImuSample s;
    s.t = Time::from_ns(i * 5000000LL);
    s.gyro = Eigen::Vector3d(0.0, 0.0, 0.3 * std::sin(i * 0.05));
    s.accel = Eigen::Vector3d(2.0 * std::sin(i * 0.1), 0.0, 9.81);
    result = init.add(s);
  }
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->static_start);
  EXPECT_GT(result->covariance(idx::vel, idx::vel), 1.0);
  EXPECT_EQ(result->state.gyro_bias, Eigen::Vector3d::Zero());
}

TEST(ImuInitializer, UsesTheStaticPrefixOfAWindowThatStartsMoving) {
  // Still for 0.3 s, then accelerating forward (a UAV's take-off roll): the mean over the whole
  // window would tilt gravity by the acceleration; the static prefix does not.
  ImuInitializer init(ImuInitOptions{});
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.005);
  const Eigen::Vector3d bg(0.002, -0.001, 0.0015);
  std::optional<ImuInitResult> result;
  for (int i = 0; i < 400 && !result; ++i) {
    const double t = i * 0.005;
    ImuSample s;
    s.t = Time::from_ns(i * 5000000LL);
    s.gyro = bg + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
    const double forward = t < 0.3 ? 0.0 : std::min(3.0, 10.0 * (t - 0.3));
    s.accel = Eigen::Vector3d(forward, 0.0, 9.81) + Eigen::Vector3d(n(rng), n(rng), n(rng));
    result = init.add(s);
  }
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->static_start) << result->summary;
  EXPECT_LE(result->state.t.ns(), Time::from_ns(300000000LL).ns());
  EXPECT_FALSE(result->later_samples.empty());
  EXPECT_EQ(result->sample_at_state.t, result->state.t);
  EXPECT_LT(result->later_samples.front().t.ns() - result->state.t.ns(), 5000001LL);
  // Level: the specific force of the prefix is (0, 0, g).
  EXPECT_LT((result->state.R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 2e-3);
  EXPECT_LT((result->state.gyro_bias - bg).norm(), 2e-4);
}

TEST(ImuInitializer, IgnoresNonFiniteSamples) {
  ImuInitializer init(ImuInitOptions{});
  ImuSample s;
  s.accel = Eigen::Vector3d(NAN, 0, 9.81);
  EXPECT_FALSE(init.add(s));
  EXPECT_EQ(init.sample_count(), 0u);
}

}  // namespace
}  // namespace livgo::esikf
