#include "estimator/esikf/rts_smoother.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace livgo::esikf {

void RtsSmootherOptions::bind(ConfigSection& s) {
  s.field("enable", enable,
          "smooth the run after the georeference (forward filter, backward RTS pass) for the "
          "trajectory and map outputs");
}

void RtsRecorder::begin(const State& x, const Covariance& P, bool frame) {
  Node n;
  n.posterior = x;
  n.predicted = x;
  n.gain.setZero();
  n.linked = false;
  n.frame = frame;
  nodes_.push_back(n);
  last_posterior_cov_ = P;
  transition_.setIdentity();
  active_ = true;
  restart_ = false;
}

void RtsRecorder::end() {
  restart_ = active_;
  active_ = false;
}

void RtsRecorder::add(const State& predicted, const Covariance& predicted_cov,
                      const State& posterior, const Covariance& posterior_cov, bool frame) {
  if (!active_) {
    if (restart_) begin(posterior, posterior_cov, frame);
    return;
  }
  Node n;
  n.posterior = posterior;
  n.predicted = predicted;
  n.frame = frame;
  // P_k+1|k^-1 through the eigen-decomposition of its correlation form: states no process
  // noise reaches (the map offset while the LiDAR holds it) can leave it singular, and
  // variances span twenty orders of magnitude (millimetres of position against the clocks of
  // systems never seen), so a floor relative to the largest eigenvalue of P itself would
  // drop the position's directions. Directions without variance carry no correction back.
  const Covariance Ps = 0.5 * (predicted_cov + predicted_cov.transpose());
  Eigen::Matrix<double, idx::dim, 1> scale;
  for (int i = 0; i < idx::dim; ++i) scale[i] = Ps(i, i) > 0.0 ? 1.0 / std::sqrt(Ps(i, i)) : 0.0;
  const Covariance correlation = scale.asDiagonal() * Ps * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Covariance> eig(correlation);
  if (eig.info() == Eigen::Success) {
    const auto& values = eig.eigenvalues();
    Eigen::Matrix<double, idx::dim, 1> inverse;
    for (int i = 0; i < idx::dim; ++i) inverse[i] = values[i] > 1e-9 ? 1.0 / values[i] : 0.0;
    const Covariance pinv = scale.asDiagonal() * eig.eigenvectors() * inverse.asDiagonal() *
                            eig.eigenvectors().transpose() * scale.asDiagonal();
    n.gain = last_posterior_cov_ * transition_.transpose() * pinv;
    n.linked = n.gain.allFinite();
  }
  if (!n.linked) n.gain.setZero();
  nodes_.push_back(n);
  last_posterior_cov_ = posterior_cov;
  transition_.setIdentity();
}

std::vector<RtsRecorder::Smoothed> RtsRecorder::smooth() const {
  std::vector<Smoothed> out(nodes_.size());
  if (nodes_.empty()) return out;
  out.back() = {nodes_.back().posterior, nodes_.back().frame};
  for (size_t k = nodes_.size() - 1; k-- > 0;) {
    const Node& next = nodes_[k + 1];
    out[k].frame = nodes_[k].frame;
    if (!next.linked) {
      out[k].state = nodes_[k].posterior;
      continue;
    }
    ErrorVector d = boxminus(out[k + 1].state, next.predicted);
    // The receiver clocks are seeded and re-seeded by the GNSS (a fresh system's first epoch,
    // a millisecond clock jump): a reset, not a measurement, kilometres apart from the
    // prediction, which the gain would carry into the position through whatever correlation
    // was there. The clocks' own information is epoch by epoch anyway: none goes back.
    d.segment<kNumClockSystems + 1>(idx::clock).setZero();
    out[k].state = boxplus(nodes_[k].posterior, next.gain * d);
    out[k].state.t = nodes_[k].posterior.t;
  }
  return out;
}

}  // namespace livgo::esikf
