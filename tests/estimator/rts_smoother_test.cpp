// The RTS recorder against the batch least-squares solution of the same linear-Gaussian
// problem (they are the same estimate), and the map-offset tie's covariance algebra.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "estimator/esikf/rts_smoother.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::esikf {
namespace {

// Position and velocity along x only (one axis of NavState), constant velocity with a
// velocity random walk, position fixes at every node except a gap in the middle (a corridor).
TEST(RtsSmoother, EqualsBatchLeastSquaresOnALinearProblem) {
  const int n = 40;
  const double dt = 0.5, q = 0.05, r = 0.3, p0 = 1.0;
  const int px = idx::pos, vx = idx::vel;
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> z(n);
  std::vector<bool> has(n);
  double pos = 0.0, vel = 1.0;
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      pos += vel * dt;
      vel += q * std::sqrt(dt) * g(rng);
    }
    z[k] = pos + r * g(rng);
    has[k] = !(k >= 15 && k < 30);
  }
  Covariance F = Covariance::Identity();
  F(px, vx) = dt;
  Covariance Q = Covariance::Zero();
  Q(vx, vx) = q * q * dt;
  // The filter, recording.
  RtsRecorder rec;
  State x;
  x.v.x() = 0.8;  // prior velocity (prior position 0)
  Covariance P = Covariance::Identity() * p0 * p0;
  std::vector<State> filtered;
  for (int k = 0; k < n; ++k) {
    State pred = x;
    Covariance Pp = P;
    if (k > 0) {
      pred.p.x() += pred.v.x() * dt;
      Pp = F * P * F.transpose() + Q;
      *rec.transition() = F;
    }
    State post = pred;
    Covariance Pk = Pp;
    if (has[k]) {
      Eigen::Matrix<double, 1, idx::dim> H = Eigen::Matrix<double, 1, idx::dim>::Zero();
      H(px) = 1.0;
      const double s = (H * Pp * H.transpose())(0) + r * r;
      const Eigen::Matrix<double, idx::dim, 1> K = Pp * H.transpose() / s;
      post = boxplus(pred, K * (z[k] - pred.p.x()));
      Pk = (Covariance::Identity() - K * H) * Pp;
    }
    if (k == 0) {
      rec.begin(post, Pk);
    } else {
      rec.add(pred, Pp, post, Pk, true);
    }
    x = post;
    P = Pk;
    filtered.push_back(post);
  }
  const std::vector<RtsRecorder::Smoothed> smoothed = rec.smooth();
  ASSERT_EQ(smoothed.size(), static_cast<size_t>(n));

  // Batch: unknowns (p_k, v_k); prior on (p_0, v_0), dynamics and fixes as weighted rows.
  const int m = 2 * n;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 + 2 * (n - 1) + n, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
  int row = 0;
  A(row, 0) = 1.0 / p0;  b(row++) = 0.0;
  A(row, 1) = 1.0 / p0;  b(row++) = 0.8 / p0;
  const double sq = q * std::sqrt(dt);
  const double tiny = 1e-6;  // position follows the velocity exactly (no position noise)
  for (int k = 1; k < n; ++k) {
    A(row, 2 * k) = 1.0 / tiny; A(row, 2 * (k - 1)) = -1.0 / tiny; A(row, 2 * (k - 1) + 1) = -dt / tiny;
    ++row;
    A(row, 2 * k + 1) = 1.0 / sq; A(row, 2 * (k - 1) + 1) = -1.0 / sq;
    ++row;
  }
  for (int k = 0; k < n; ++k) {
    if (!has[k]) continue;
    A(row, 2 * k) = 1.0 / r; b(row++) = z[k] / r;
  }
  const Eigen::VectorXd sol = A.topRows(row).colPivHouseholderQr().solve(b.head(row));
  double moved = 0.0;
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(smoothed[k].state.p.x(), sol(2 * k), 1e-4) << "node " << k;
    EXPECT_NEAR(smoothed[k].state.v.x(), sol(2 * k + 1), 1e-4) << "node " << k;
    moved = std::max(moved, std::abs(smoothed[k].state.p.x() - filtered[k].p.x()));
  }
  EXPECT_GT(moved, 0.05);  // the gap's positions did change
  // The last node is the filter's own.
  EXPECT_DOUBLE_EQ(smoothed.back().state.p.x(), filtered.back().p.x());
}

TEST(RtsSmoother, ABrokenChainIsNotSmoothedAcross) {
  RtsRecorder rec;
  State a, b;
  Covariance P = Covariance::Identity();
  rec.begin(a, P);
  b.p.x() = 5.0;
  rec.begin(b, P);  // a new chain: the first node keeps its posterior
  State c = b;
  c.p.x() = 6.0;
  *rec.transition() = Covariance::Identity();
  rec.add(b, P * 2.0, c, P, true);
  const auto s = rec.smooth();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].state.p.x(), 0.0);
  EXPECT_NEAR(s[1].state.p.x(), 5.5, 1e-9);  // half way: gain P / 2P
  EXPECT_DOUBLE_EQ(s[2].state.p.x(), 6.0);

  // A re-localisation ends the chain; the next node starts a new one, which later nodes
  // smooth, but not across the break.
  rec.end();
  EXPECT_FALSE(rec.active());
  State d = c;
  d.p.x() = 10.0;
  rec.add(d, P, d, P, true);  // starts the new chain
  EXPECT_TRUE(rec.active());
  State e = d;
  e.p.x() = 11.0;
  *rec.transition() = Covariance::Identity();
  rec.add(d, P * 2.0, e, P, true);
  const auto t = rec.smooth();
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t[2].state.p.x(), 6.0);  // the old chain's end, untouched by the new one
  EXPECT_NEAR(t[3].state.p.x(), 10.5, 1e-9);
  EXPECT_TRUE(t[3].frame);
}

TEST(RtsSmoother, AClockSeededByTheGnssDoesNotReachThePosition) {
  // The first epoch after the georeference seeds the GPS clock 75 km from the state's zero; a
  // little correlation of position and clock in the covariances must not turn that into
  // metres of position (a simulated open field went 17 m up that way).
  RtsRecorder rec;
  State a;
  Covariance P = Covariance::Identity();
  P(idx::pos + 2, idx::clock) = P(idx::clock, idx::pos + 2) = 0.3;
  rec.begin(a, P);
  *rec.transition() = Covariance::Identity();
  State seeded = a;
  seeded.clock_bias_m[0] = 7.5e4;
  seeded.clock_drift_mps = 40.0;
  Covariance predicted = 2.0 * P;
  predicted(idx::pos + 2, idx::clock) = predicted(idx::clock, idx::pos + 2) = 0.0;
  rec.add(a, predicted, seeded, P, true);
  const auto s = rec.smooth();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_LT(s[0].state.p.norm(), 1e-9);
  EXPECT_DOUBLE_EQ(s[1].state.clock_bias_m[0], 7.5e4);  // the last node is the filter's
}

// A corridor with the map offset (lio_map_offset): before it the rows see p - m, in it
// nothing and the offset is tied to the position after every node (m' = p + (m - p) as
// estimated), after it p - m again, against the map the corridor laid. Along x, with a
// constant velocity error to find: the smoother with the tie as part of the transition
// (RtsRecorder::apply_transition) must equal batch least squares over (p, v, m) with the tie
// as exact rows, and the velocity seen after the corridor must move the corridor's positions.
TEST(RtsSmoother, TheMapOffsetTieIsATransition) {
  const int n = 50, first = 15, last = 35;  // nodes first..last-1: the corridor
  const double dt = 0.5, q = 0.02, r = 0.01, sv = 0.5;
  const int px = idx::pos, vx = idx::vel, mx = idx::map_offset;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> truth_p(n), truth_m(n), z(n);
  double pos = 0.0, vel = 1.0, offset = 0.0;
  Covariance F = Covariance::Identity();
  F(px, vx) = dt;
  Covariance Q = Covariance::Zero();
  Q(vx, vx) = q * q * dt;
  Eigen::Matrix3d weak = Eigen::Matrix3d::Zero();
  weak(0, 0) = 1.0;
  const Covariance T = map_offset_tie_transition(weak);
  const auto in_corridor = [&](int k) { return k >= first && k < last; };

  RtsRecorder rec;
  State x;
  x.v.x() = 0.9;  // 0.1 m/s off
  Covariance P = Covariance::Identity() * 1e-2;
  P(vx, vx) = sv * sv;
  P(mx, mx) = 1e-8;
  std::vector<State> filtered;
  std::vector<double> tie_constant(n, 0.0);  // (m - p) as estimated at each tie
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      pos += vel * dt;
      vel += q * std::sqrt(dt) * g(rng);
    }
    truth_p[k] = pos;
    truth_m[k] = offset;
    z[k] = pos - offset + r * g(rng);
    State pred = x;
    Covariance Pp = P;
    if (k > 0) {
      pred.p.x() += pred.v.x() * dt;
      Pp = F * P * F.transpose() + Q;
      *rec.transition() = F * (*rec.transition());
    }
    State post = pred;
    Covariance Pk = Pp;
    if (!in_corridor(k)) {
      Eigen::Matrix<double, 1, idx::dim> H = Eigen::Matrix<double, 1, idx::dim>::Zero();
      H(px) = 1.0;
      H(mx) = -1.0;
      const double s = (H * Pp * H.transpose())(0) + r * r;
      const Eigen::Matrix<double, idx::dim, 1> K = Pp * H.transpose() / s;
      post = boxplus(pred, K * (z[k] - (pred.p.x() - pred.map_offset.x())));
      Pk = (Covariance::Identity() - K * H) * Pp;
    }
    if (k == 0) {
      rec.begin(post, Pk);
    } else {
      rec.add(pred, Pp, post, Pk, true);
    }
    filtered.push_back(post);
    x = post;
    P = Pk;
    if (in_corridor(k)) {  // the map laid here sits at the pose: the true offset follows
      tie_constant[k] = x.map_offset.x() - x.p.x();
      offset = pos + tie_constant[k];
      tie_map_offset_to_position(P, weak, nullptr);
      rec.apply_transition(T);
    }
  }
  const std::vector<RtsRecorder::Smoothed> smoothed = rec.smooth();
  ASSERT_EQ(smoothed.size(), static_cast<size_t>(n));

  // Batch over (p_k, v_k, m_k): priors, dynamics (m_k+1 = m_k, or = p_k + c_k after a tie),
  // rows p_k - m_k outside the corridor.
  const int m = 3 * n;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 + 3 * (n - 1) + n, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
  int row = 0;
  A(row, 0) = 1.0 / 0.1;  b(row++) = 0.0;
  A(row, 1) = 1.0 / sv;   b(row++) = 0.9 / sv;
  A(row, 2) = 1.0 / 1e-4; b(row++) = 0.0;
  const double sq = q * std::sqrt(dt), tiny = 1e-6;
  for (int k = 1; k < n; ++k) {
    const int a = 3 * (k - 1), c = 3 * k;
    A(row, c) = 1.0 / tiny; A(row, a) = -1.0 / tiny; A(row, a + 1) = -dt / tiny; ++row;
    A(row, c + 1) = 1.0 / sq; A(row, a + 1) = -1.0 / sq; ++row;
    if (in_corridor(k - 1)) {
      A(row, c + 2) = 1.0 / tiny; A(row, a) = -1.0 / tiny; b(row) = tie_constant[k - 1] / tiny;
    } else {
      A(row, c + 2) = 1.0 / tiny; A(row, a + 2) = -1.0 / tiny;
    }
    ++row;
  }
  for (int k = 0; k < n; ++k) {
    if (in_corridor(k)) continue;
    A(row, 3 * k) = 1.0 / r; A(row, 3 * k + 2) = -1.0 / r; b(row++) = z[k] / r;
  }
  const Eigen::VectorXd sol = A.topRows(row).colPivHouseholderQr().solve(b.head(row));
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(smoothed[k].state.p.x(), sol(3 * k), 1e-3) << "node " << k;
    EXPECT_NEAR(smoothed[k].state.map_offset.x(), sol(3 * k + 2), 1e-3) << "node " << k;
  }
  // The filter leaves the corridor's end about 0.1 m/s x 10 s off; the velocity seen after it
  // brings the smoothed pose most of the way back (the rest is the velocity walk's).
  const int end = last - 1;
  const double filter_error = std::abs(filtered[end].p.x() - truth_p[end]);
  EXPECT_GT(filter_error, 0.5);
  EXPECT_LT(std::abs(smoothed[end].state.p.x() - truth_p[end]), 0.3 * filter_error);
}

TEST(MapOffsetTie, GivesTheOffsetThePositionsErrorAlongTheWeakDirection) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix<double, idx::dim, idx::dim> L;
  for (int i = 0; i < idx::dim; ++i)
    for (int j = 0; j < idx::dim; ++j) L(i, j) = g(rng);
  Covariance P = L * L.transpose() / idx::dim + Covariance::Identity();
  Eigen::Matrix<double, idx::dim, Eigen::Dynamic> cross = Eigen::MatrixXd::Random(idx::dim, 2);
  const Covariance before = P;
  const Eigen::Vector3d u = Eigen::Vector3d(1.0, 0.2, 0.0).normalized();
  const Eigen::Matrix3d weak = u * u.transpose();
  tie_map_offset_to_position(P, weak, &cross);
  // T as a full matrix, the reference.
  Covariance T = Covariance::Identity();
  T.block<3, 3>(idx::map_offset, idx::map_offset) = Eigen::Matrix3d::Identity() - weak;
  T.block<3, 3>(idx::map_offset, idx::pos) = weak;
  EXPECT_TRUE(P.isApprox(T * before * T.transpose(), 1e-12));
  EXPECT_TRUE(T.isApprox(map_offset_tie_transition(weak)));
  // Along u, p - m has no variance left; across it nothing changed.
  Eigen::Matrix<double, 1, idx::dim> d = Eigen::Matrix<double, 1, idx::dim>::Zero();
  d.segment<3>(idx::pos) = u.transpose();
  d.segment<3>(idx::map_offset) = -u.transpose();
  EXPECT_NEAR((d * P * d.transpose())(0), 0.0, 1e-12);
  const Eigen::Vector3d w = Eigen::Vector3d(-0.2, 1.0, 0.0).normalized();
  Eigen::Matrix<double, 1, idx::dim> e = Eigen::Matrix<double, 1, idx::dim>::Zero();
  e.segment<3>(idx::map_offset) = w.transpose();
  EXPECT_NEAR((e * P * e.transpose())(0), (e * before * e.transpose())(0), 1e-12);
  // The position's own block is untouched.
  const Eigen::Matrix3d pos_after = P.block<3, 3>(idx::pos, idx::pos);
  const Eigen::Matrix3d pos_before = before.block<3, 3>(idx::pos, idx::pos);
  EXPECT_TRUE(pos_after.isApprox(pos_before));
}

}  // namespace
}  // namespace livgo::esikf
