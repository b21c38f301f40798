#include "estimator/esikf/iterated_update.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace livgo::esikf {

void IteratedUpdateOptions::bind(ConfigSection& s) {
  s.field("max_iterations", max_iterations, "iterations of the iterated update");
  s.field("converged_rotation_rad", converged_rotation_rad, "step below which it has converged");
  s.field("converged_position_m", converged_position_m, "step below which it has converged");
  s.field("reassociate_factor", reassociate_factor,
          "re-associate while the step exceeds this times the convergence limits");
}

namespace {

struct NormalEquations {
  Covariance HtVH = Covariance::Zero();
  ErrorVector HtVr = ErrorVector::Zero();
  Covariance raw_HtVH = Covariance::Zero();  // before weak directions were dropped
  int dropped = 0;
  // Dropped directions that are mostly position: unit directions in G (orthonormal columns).
  Eigen::Matrix<double, 3, Eigen::Dynamic> weak_positions;
};

int column_of(const Linearization& lin, int state_index) {
  for (size_t c = 0; c < lin.columns.size(); ++c)
    if (lin.columns[c] == state_index) return static_cast<int>(c);
  return -1;
}

// The position part (unit, in G) of the dropped directions whose position share (in the
// model's unscaled coordinates) is at least half, orthonormalised. Rows that also see the map
// offset see p - m only: a dropped direction's position part is then its p - m part, and the
// directions that move p and m together (unobservable by construction, always dropped) are
// not weak positions.
Eigen::Matrix<double, 3, Eigen::Dynamic> weak_position_directions(
    const Linearization& lin, const std::vector<Eigen::VectorXd>& dropped) {
  const int pos_col = column_of(lin, idx::pos);
  const int offset_col = column_of(lin, idx::map_offset);
  const int cols = static_cast<int>(lin.columns.size());
  std::vector<Eigen::Vector3d> out;
  if (pos_col < 0 || pos_col + 3 > cols) return {};
  const bool relative = offset_col >= 0 && offset_col + 3 <= cols;
  for (const Eigen::VectorXd& x : dropped) {
    Eigen::Vector3d d = x.segment<3>(pos_col);
    double total = x.squaredNorm();
    if (relative) {
      // The direction as the rows see it: rotation and p - m. Within the rows' null space
      // the eigen-solver may mix a weak p - m direction with p + m ones; the p - m part is
      // the weak direction either way, so it is normalised before the share test.
      d -= x.segment<3>(offset_col);
      total += d.squaredNorm() - x.segment<3>(pos_col).squaredNorm() -
               x.segment<3>(offset_col).squaredNorm();
      if (!(total > 1e-12 * x.squaredNorm())) continue;  // p and m together only
      d /= std::sqrt(total);
      total = 1.0;
    }
    if (d.squaredNorm() < 0.5 * total) continue;
    for (const Eigen::Vector3d& e : out) d -= e * e.dot(d);
    if (d.norm() < 0.3) continue;
    out.push_back(d.normalized());
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> m(3, static_cast<int>(out.size()));
  for (size_t i = 0; i < out.size(); ++i) m.col(static_cast<int>(i)) = out[i];
  return m;
}

// In scaled coordinates y = S x the information is S^-1 A S^-1 = U L U^T. Keeping only the
// eigen-directions Q = U_s U_s^T with eigenvalue >= floor gives, back in x, A' = P^T A P and
// b' = P^T b with P = S^-1 Q S.
int drop_weak_directions(const Linearization& lin, Eigen::MatrixXd& A, Eigen::VectorXd& b,
                         std::vector<Eigen::VectorXd>* dropped_directions = nullptr) {
  const int k = static_cast<int>(A.rows());
  const Eigen::VectorXd scale =
      lin.column_scale.size() == k ? lin.column_scale : Eigen::VectorXd::Ones(k);
  const Eigen::MatrixXd scaled = scale.cwiseInverse().asDiagonal() * A *
                                 scale.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success) return 0;
  const bool has_noise = lin.noise_information_factor > 0.0 && lin.noise_information.rows() == k &&
                         lin.noise_information.cols() == k;
  Eigen::MatrixXd noise_scaled;
  if (has_noise) {
    noise_scaled = scale.cwiseInverse().asDiagonal() * lin.noise_information *
                   scale.cwiseInverse().asDiagonal();
  }
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(k, k);
  int dropped = 0;
  for (int i = 0; i < k; ++i) {
    const Eigen::VectorXd u = eig.eigenvectors().col(i);
    const double floor =
        has_noise ? std::max(lin.min_information,
                             lin.noise_information_factor * u.dot(noise_scaled * u))
                  : lin.min_information;
    if (eig.eigenvalues()[i] >= floor) {
      Q += u * u.transpose();
    } else {
      ++dropped;
      if (dropped_directions) dropped_directions->push_back(scale.cwiseInverse().asDiagonal() * u);
    }
  }
  if (dropped == 0) return 0;
  const Eigen::MatrixXd P = scale.cwiseInverse().asDiagonal() * Q * scale.asDiagonal();
  A = P.transpose() * A * P;
  b = P.transpose() * b;
  return dropped;
}

// With rows sharing group errors the rows' covariance is V + U Sigma U^T, block-diagonal by
// group; per group (Woodbury, written without Sigma^-1: a plane's covariance is singular)
//   H^T (V + U Sigma U^T)^-1 H = H^T V^-1 H - A^T M A,  A = U^T V^-1 H,
//   M = (I + Sigma U^T V^-1 U)^-1 Sigma,  and the same with r in place of H on the right.
void subtract_shared_errors(const Linearization& lin, const Eigen::VectorXd& w,
                            Eigen::MatrixXd& HtVH, Eigen::VectorXd& HtVr) {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const int k = static_cast<int>(lin.columns.size());
  const size_t groups = lin.shared_covariance.size();
  // Group g's A is rows 6g..6g+5 of one matrix: one allocation for all groups.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * static_cast<Eigen::Index>(groups), k);
  std::vector<Mat6> B(groups, Mat6::Zero());
  std::vector<Vec6> c(groups, Vec6::Zero());
  for (int i = 0; i < lin.rows(); ++i) {
    const int g = lin.shared_group[i];
    if (g < 0 || static_cast<size_t>(g) >= groups) continue;
    const Vec6 u = lin.shared_sensitivity.row(i).transpose() * w[i];
    A.middleRows<6>(6 * g).noalias() += u * lin.jacobian.row(i);
    B[g].noalias() += u * lin.shared_sensitivity.row(i);
    c[g] += u * lin.residual[i];
  }
  Eigen::MatrixXd MA(6, k);  // reused by every group
  for (size_t g = 0; g < groups; ++g) {
    const Mat6& sigma = lin.shared_covariance[g];
    Mat6 I_plus = sigma * B[g];
    I_plus.diagonal().array() += 1.0;
    const Mat6 M = I_plus.partialPivLu().solve(sigma);
    const auto A_g = A.middleRows<6>(6 * static_cast<Eigen::Index>(g));
    MA.noalias() = M * A_g;
    HtVH.noalias() -= A_g.transpose() * MA;
    HtVr.noalias() -= A_g.transpose() * (M * c[g]);
  }
  HtVH = 0.5 * (HtVH + HtVH.transpose()).eval();
}

// Accumulates H^T V^-1 H and H^T V^-1 r over the touched columns only: LiDAR touches 6 of 23.
NormalEquations normal_equations(const Linearization& lin) {
  const int k = static_cast<int>(lin.columns.size());
  const Eigen::VectorXd w = lin.variance.cwiseInverse();
  const Eigen::MatrixXd Hw = lin.jacobian.transpose() * w.asDiagonal();  // k x m
  Eigen::MatrixXd HtVH = Hw * lin.jacobian;
  Eigen::VectorXd HtVr = Hw * lin.residual;
  if (lin.has_shared_errors()) subtract_shared_errors(lin, w, HtVH, HtVr);
  NormalEquations n;
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) n.raw_HtVH(lin.columns[a], lin.columns[b]) += HtVH(a, b);
  }
  if (lin.drops_weak_directions()) {
    const bool freeze = lin.freeze_weak_motion != WeakMotionFreeze::off;
    std::vector<Eigen::VectorXd> dropped;
    n.dropped = drop_weak_directions(lin, HtVH, HtVr, freeze ? &dropped : nullptr);
    if (freeze) n.weak_positions = weak_position_directions(lin, dropped);
  }
  for (int a = 0; a < k; ++a) {
    n.HtVr[lin.columns[a]] += HtVr[a];
    for (int b = 0; b < k; ++b) n.HtVH(lin.columns[a], lin.columns[b]) += HtVH(a, b);
  }
  return n;
}

Eigen::MatrixXd dense_jacobian(const Linearization& lin) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(lin.rows(), idx::dim);
  for (size_t c = 0; c < lin.columns.size(); ++c) H.col(lin.columns[c]) = lin.jacobian.col(c);
  return H;
}

// Inverse of the boxminus Jacobian: only its rotation and gravity blocks differ from I.
Covariance inverse_boxminus_jacobian(const Covariance& J) {
  Covariance inv = Covariance::Identity();
  inv.block<3, 3>(idx::rot, idx::rot) = J.block<3, 3>(idx::rot, idx::rot).inverse();
  inv.block<2, 2>(idx::gravity, idx::gravity) =
      J.block<2, 2>(idx::gravity, idx::gravity).inverse();
  return inv;
}

bool valid_linearization(const Linearization& lin) {
  const int m = lin.rows();
  return m > 0 && lin.jacobian.rows() == m &&
         lin.jacobian.cols() == static_cast<Eigen::Index>(lin.columns.size()) &&
         lin.variance.size() == m && lin.residual.allFinite() && lin.jacobian.allFinite() &&
         (lin.variance.array() > 0.0).all();
}

// The update with the joint prior Pj = [P C; C^T Pc] of state and consider block and rows
// Hj = [H G]. Pj is singular right after a block is taken (a copy of part of the state), so
// neither its inverse (information form) nor, with many rows, the m x m innovation covariance
// (slow: GNSS epochs have up to ~90 rows) is used, but Pj Hj^T (Hj Pj Hj^T + V)^-1 =
// (I + Pj Hj^T V^-1 Hj)^-1 Pj Hj^T V^-1, an (n + c)-square solve. The joint posterior is then
// (I + Pj Hj^T V^-1 Hj)^-1 Pj; its state block and cross block are kept.
ErrorVector consider_step(const Linearization& lin, const Covariance& P,
                          const Eigen::Matrix<double, idx::dim, Eigen::Dynamic>& C,
                          const Eigen::MatrixXd& Pc, const ErrorVector& offset,
                          Covariance& posterior, Eigen::Matrix<double, idx::dim, Eigen::Dynamic>& cross) {
  const int c = static_cast<int>(Pc.rows());
  const int n = idx::dim + c;
  Eigen::MatrixXd Pj(n, n);
  Pj.topLeftCorner<idx::dim, idx::dim>() = P;
  Pj.topRightCorner(idx::dim, c) = C;
  Pj.bottomLeftCorner(c, idx::dim) = C.transpose();
  Pj.bottomRightCorner(c, c) = Pc;
  Eigen::MatrixXd Hj = Eigen::MatrixXd::Zero(lin.rows(), n);
  Hj.leftCols<idx::dim>() = dense_jacobian(lin);
  Hj.rightCols(c) = lin.consider_jacobian;
  const Eigen::MatrixXd HtW = Hj.transpose() * lin.variance.cwiseInverse().asDiagonal();  // n x m
  Eigen::MatrixXd M = Pj * (HtW * Hj);
  M.diagonal().array() += 1.0;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  // The consider block's prior mean is its value: offset 0 there.
  Eigen::VectorXd offset_j = Eigen::VectorXd::Zero(n);
  offset_j.head<idx::dim>() = offset;
  const Eigen::VectorXd innovation = lin.residual + Hj * offset_j;
  const Eigen::VectorXd step = -offset_j + lu.solve(Pj * (HtW * innovation));
  const Eigen::MatrixXd joint = lu.solve(Pj);
  posterior = joint.topLeftCorner<idx::dim, idx::dim>();
  cross = joint.topRightCorner(idx::dim, c);
  return step.head<idx::dim>();
}

// The projector onto the frozen state directions (Linearization::freeze_weak_motion and
// held_accel_bias). The accelerometer-bias directions of both can overlap (a horizontal weak
// direction is held twice before the first turn), so that block is the projector onto their
// span, not the sum of their outer products. A weak direction off the held plane makes that
// span all three axes: no bias component may move then. weak_positions is orthonormal.
Covariance frozen_projector(const Linearization& lin, const NormalEquations& ne,
                            const State& x) {
  Covariance Pi = Covariance::Zero();
  const Eigen::Matrix3d weak_projector = ne.weak_positions * ne.weak_positions.transpose();
  Pi.block<3, 3>(idx::pos, idx::pos) = weak_projector;
  Pi.block<3, 3>(idx::vel, idx::vel) = weak_projector;
  // The map offset along d too: otherwise the rows would move p - m along d through m.
  if (column_of(lin, idx::map_offset) >= 0) {
    Pi.block<3, 3>(idx::map_offset, idx::map_offset) = weak_projector;
  }
  const bool weak_bias = lin.freeze_weak_motion == WeakMotionFreeze::with_accel_bias;
  const Eigen::Index weak = weak_bias ? ne.weak_positions.cols() : 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> bias_dirs(3, weak + lin.held_accel_bias.cols());
  if (weak > 0) bias_dirs.leftCols(weak) = x.R.transpose() * ne.weak_positions;
  bias_dirs.rightCols(lin.held_accel_bias.cols()) = lin.held_accel_bias;
  if (bias_dirs.cols() > 0) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(bias_dirs, Eigen::ComputeThinU);
    for (int i = 0; i < svd.singularValues().size(); ++i) {
      if (svd.singularValues()[i] < 1e-6) break;  // sorted: the rest is a repeated direction
      const Eigen::Vector3d u = svd.matrixU().col(i);
      Pi.block<3, 3>(idx::accel_bias, idx::accel_bias) += u * u.transpose();
    }
  }
  return Pi;
}

}  // namespace

UpdateResult iterated_update(State& x, Covariance& P, MeasurementModel& model,
                             const IteratedUpdateOptions& options, ConsiderBlock* consider) {
  using Cross = Eigen::Matrix<double, idx::dim, Eigen::Dynamic>;
  const bool has_consider = consider && consider->size() > 0;
  UpdateResult result;
  const State prior = x;
  const Covariance prior_cov = P;
  State iterate = x;
  Covariance posterior_cov = P;
  Cross posterior_cross;
  bool reassociate = true;
  Linearization lin;

  for (int it = 0; it < std::max(1, options.max_iterations); ++it) {
    if (!model.linearize(iterate, reassociate, lin) || !valid_linearization(lin)) break;
    result.applied = true;
    result.iterations = it + 1;
    result.rows = lin.rows();

    const ErrorVector dx = boxminus(iterate, prior);
    const Covariance J_inv = inverse_boxminus_jacobian(boxminus_jacobian(iterate, prior));
    // The prior, moved to the current iterate's tangent space.
    const Covariance P_it = J_inv * prior_cov * J_inv.transpose();
    const ErrorVector offset = J_inv * dx;  // where the prior mean lies, seen from the iterate

    const NormalEquations ne = normal_equations(lin);
    result.information = ne.raw_HtVH;
    result.dropped_directions = ne.dropped;
    const bool sees_consider = has_consider && lin.consider_jacobian.rows() == lin.rows() &&
                               lin.consider_jacobian.cols() == consider->size();
    const Cross C_it = has_consider ? Cross(J_inv * consider->cross) : Cross();
    ErrorVector step;
    // Weak directions can only be dropped from the information, shared errors are only
    // modelled there, and the Schmidt update of frozen or held states is written there, so
    // that form is used then.
    // Rows correlated with a consider block need the joint prior of state and block instead.
    if (sees_consider) {
      step = consider_step(lin, P_it, C_it, consider->covariance, offset, posterior_cov,
                           posterior_cross);
    } else if (lin.rows() > idx::dim || lin.drops_weak_directions() || lin.has_shared_errors() ||
               lin.held_accel_bias.cols() > 0) {
      // Information form: (P^-1 + H^T V^-1 H) d = H^T V^-1 r - P^-1 offset.
      const Covariance P_inv = P_it.ldlt().solve(Covariance::Identity());
      const Covariance A = P_inv + ne.HtVH;
      const Eigen::LDLT<Covariance> A_ldlt(A);
      step = A_ldlt.solve(ne.HtVr - P_inv * offset);
      posterior_cov = A_ldlt.solve(Covariance::Identity());
      // Skipped with a consider block (the GNSS's TDCP anchor, which the LiDAR update also
      // carries once the fusion runs): its cross-covariance would need the same gain.
      if ((ne.weak_positions.cols() > 0 || lin.held_accel_bias.cols() > 0) && !has_consider) {
        // Schmidt update of the frozen directions: gain S K, S = I - Pi; with K H = M A and
        // K V K^T = M A M (M the full posterior, A the information):
        //   P+ = (I - S M A) P (I - S M A)^T + S M A M S^T.
        const Covariance S = Covariance::Identity() - frozen_projector(lin, ne, iterate);
        step = S * step;
        const Covariance SMA = S * posterior_cov * ne.HtVH;
        const Covariance I_SMA = Covariance::Identity() - SMA;
        posterior_cov = I_SMA * P_it * I_SMA.transpose() + SMA * posterior_cov * S.transpose();
      }
      // I - K H = (P^-1 + H^T V^-1 H)^-1 P^-1 maps the prior's errors to the posterior's.
      if (has_consider) posterior_cross = posterior_cov * (P_inv * C_it);
    } else {
      const Eigen::MatrixXd H = dense_jacobian(lin);
      Eigen::MatrixXd S = H * P_it * H.transpose();
      S.diagonal() += lin.variance;
      const Eigen::MatrixXd K = P_it * H.transpose() *
                                S.ldlt().solve(Eigen::MatrixXd::Identity(lin.rows(), lin.rows()));
      step = -offset + K * (lin.residual + H * offset);
      posterior_cov = (Covariance::Identity() - K * H) * P_it;
      if (has_consider) posterior_cross = C_it - K * (H * C_it);
    }
    if (!step.allFinite()) {
      result.applied = false;
      break;
    }
    iterate = boxplus(iterate, step);

    const double rot_step = step.segment<3>(idx::rot).norm();
    const double pos_step = step.segment<3>(idx::pos).norm();
    result.converged =
        rot_step < options.converged_rotation_rad && pos_step < options.converged_position_m;
    if (result.converged) break;
    reassociate = rot_step > options.reassociate_factor * options.converged_rotation_rad ||
                  pos_step > options.reassociate_factor * options.converged_position_m;
  }
  if (!result.applied) return result;
  x = iterate;
  P = 0.5 * (posterior_cov + posterior_cov.transpose());
  if (has_consider) consider->cross = posterior_cross;
  return result;
}

}  // namespace livgo::esikf
