#pragma once
// Fixed-interval Rauch-Tung-Striebel smoothing of the filter's run, for the outputs of a
// batch run. The filter's state at a time knows only the measurements before it; after a
// stretch of dead reckoning (a corridor without GNSS, where the LiDAR holds nothing along
// the corridor) the first GNSS fixes move the state, but the poses inside the stretch keep
// the drift. The backward pass carries each correction to the earlier states through the
// propagation's transition and the filter's covariances:
//
//   C_k = P_k|k Phi_k+1^T P_k+1|k^-1,   x_k|N = x_k|k (+) C_k (x_k+1|N (-) x_k+1|k)
//
// (on the manifold to first order, as the filter's own boxplus/boxminus). The recorder keeps
// per node the posterior state, the next node's prediction and C_k, not the covariances, so
// memory is one 26x26 matrix and two states per node (about 6 kB; 20 nodes per second with a
// 10 Hz LiDAR and 10 Hz GNSS: 70 MB for 10 minutes). No I/O.
#include <vector>

#include "core/config.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::esikf {

// YAML section `smoother`.
struct RtsSmootherOptions {
  // Record the run after the georeference and smooth its outputs. Off by default: on the
  // simulated urban drive and UAV flight the smoothed outputs were worse than the filter's
  // (see README "GNSS fusion"); config/presets/handheld.yaml turns it on.
  bool enable = false;
  void bind(ConfigSection& s);
};

class RtsRecorder {
 public:
  // Starts a chain at a posterior (the georeference's conditioned state). A running chain
  // ends there: nothing links the two.
  void begin(const State& x, const Covariance& P, bool frame = false);
  // A re-localisation: nothing links the states across it. The next add() starts a new chain
  // at its posterior.
  void end();
  bool active() const { return active_; }

  // The propagation's error-state transition since the last node (Phi := F Phi).
  Covariance* transition() { return active_ ? &transition_ : nullptr; }
  // A deterministic change of the error state right after the last node (the map offset's tie
  // to the position, esikf::map_offset_tie_transition): Phi := T Phi.
  void apply_transition(const Covariance& T) {
    if (active_) transition_ = T * transition_;
  }
  // A node: the prediction to its time (state and covariance before its update) and the
  // posterior after it (the same when the node had no update). `frame` marks LiDAR frames.
  void add(const State& predicted, const Covariance& predicted_cov, const State& posterior,
           const Covariance& posterior_cov, bool frame);

  struct Smoothed {
    State state;
    bool frame = false;
  };
  // Every node since the first begin(), in time order, smoothed within its chain.
  std::vector<Smoothed> smooth() const;

 private:
  struct Node {
    State posterior;
    State predicted;             // this node's prediction (unused for a chain's first node)
    Covariance gain;             // C_k of the previous node toward this one
    bool linked = false;         // gain links the previous node to this one
    bool frame = false;
  };
  bool active_ = false;
  bool restart_ = false;  // end() was called on a running chain
  std::vector<Node> nodes_;
  Covariance last_posterior_cov_ = Covariance::Zero();
  Covariance transition_ = Covariance::Identity();
};

}  // namespace livgo::esikf
