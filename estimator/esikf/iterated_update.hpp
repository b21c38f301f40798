#pragma once
// The one iterated ESIKF update every sensor uses (FAST-LIO2 / FAST-LIVO2 form). A sensor
// provides a MeasurementModel; the update relinearises it at each iterate, lets it
// re-associate while the state still moves, and solves in information form when there are
// more measurements than states (LiDAR) and in covariance form otherwise (GNSS).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/config.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::esikf {

// What a dropped position direction d leaves to the prior (Linearization::freeze_weak_motion).
enum class WeakMotionFreeze : std::uint8_t {
  off,                // nothing: the rows' corrections reach p, v and biases along d
  position_velocity,  // p and v along d
  with_accel_bias,    // also the accelerometer bias along R^T d
};

// A model linearised at one state: residual r = z - h(x), Jacobian of h over the error-state
// columns it touches, and independent measurement noise (variance per row).
struct Linearization {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;  // rows x columns.size(): d h(x (+) d) / d d at d = 0
  std::vector<int> columns;  // error-state indices, see state.hpp
  Eigen::VectorXd variance;
  // Weak directions. A model whose rows share errors (LiDAR points matched to planes fitted
  // from the same noisy map) claims information it does not have where its geometry is weak:
  // flat ground "observes" horizontal position through plane tilts that are only noise, and
  // the filter, trusting it frame after frame, drags its velocity. When min_information > 0,
  // eigen-directions of H^T V^-1 H (over `columns`, each column multiplied by column_scale so
  // that all are in comparable units) with eigenvalue below it carry no information: the
  // update leaves the prior alone there (Zhang et al. 2016, "solution remapping").
  double min_information = 0.0;
  Eigen::VectorXd column_scale;  // empty: all 1
  // The information the rows' shared map errors alone would give (columns x columns, unscaled;
  // empty: not known). A LiDAR plane's normal is fitted with an error, so every row matched to
  // it "observes" the directions along the plane by that error's size. Eigen-directions with
  // less information than noise_information_factor times this are dropped as well.
  Eigen::MatrixXd noise_information;
  double noise_information_factor = 0.0;
  // What the update may still change along a dropped position direction d (unit, in G).
  // Dropping d from the information keeps the rows from observing it, but the correction of
  // the states they do observe still reaches p, v and the accelerometer bias along d through
  // the prior's cross-covariances; in a corridor those come from map errors the filter does
  // not model and kick the velocity along the axis by centimetres per second. With the
  // freeze on, those components are Schmidt ("consider") states of this update: not
  // corrected, their covariance and cross-covariances updated consistently (Joseph form).
  WeakMotionFreeze freeze_weak_motion = WeakMotionFreeze::off;
  // Accelerometer-bias directions (body frame, at the linearisation point) the update leaves
  // to the prior as Schmidt states, whatever the rows' geometry: the horizontal bias before
  // the rig has turned, where only its sum with the gravity tilt is observable and every
  // correction of it is the LiDAR's correlated map errors (PointToPlaneModel). Empty: none.
  Eigen::Matrix<double, 3, Eigen::Dynamic> held_accel_bias;
  bool drops_weak_directions() const {
    return min_information > 0.0 || (noise_information_factor > 0.0 && noise_information.size() > 0);
  }
  // Errors shared by groups of rows. A LiDAR plane is fitted once, with an error in its normal
  // and centre, and every point matched to it sees that same error: counted per row, a plane
  // with a hundred points claims a hundred times what its fit allows. Row i of group
  // g = shared_group[i] (-1: its own noise only) has the error shared_sensitivity.row(i) e_g,
  // e_g ~ N(0, shared_covariance[g]), on top of `variance`, which is then its own noise only.
  // The information form uses the rows' joint covariance V + U Sigma U^T (the Woodbury form,
  // one 6x6 solve per group); the covariance and consider forms see `variance` only.
  std::vector<int> shared_group;  // empty: no shared errors
  Eigen::Matrix<double, Eigen::Dynamic, 6> shared_sensitivity;
  std::vector<Eigen::Matrix<double, 6, 6>> shared_covariance;
  bool has_shared_errors() const {
    return !shared_covariance.empty() && shared_group.size() == static_cast<size_t>(rows()) &&
           shared_sensitivity.rows() == rows();
  }
  // d h / d (consider error), rows x ConsiderBlock::size(), for rows that also depend on the
  // consider block passed to iterated_update (TDCP on its anchor). Empty: they do not.
  Eigen::MatrixXd consider_jacobian;

  int rows() const { return static_cast<int>(residual.size()); }
};

class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  // Linearises at x. `reassociate` is true on the first iteration and while the state still
  // moves more than IteratedUpdateOptions allow; a model with data association (LiDAR
  // planes) redoes it then and keeps it otherwise. Returns false when it has nothing to say.
  virtual bool linearize(const State& x, bool reassociate, Linearization& out) = 0;
};

// YAML section `update`.
struct IteratedUpdateOptions {
  int max_iterations = 5;
  // Converged when the step is below these (rad, m): FAST-LIO2 uses 1e-3 on every entry.
  double converged_rotation_rad = 1e-4;
  double converged_position_m = 1e-3;
  // Re-associate while the step is larger than this factor times the convergence limits.
  double reassociate_factor = 10.0;
  void bind(ConfigSection& s);
};

struct UpdateResult {
  bool applied = false;   // false: the model returned nothing, state and covariance unchanged
  bool converged = false;
  int iterations = 0;
  int rows = 0;           // measurements in the last linearisation
  // H^T V^-1 H of the last linearisation (the update's information on each state column),
  // before weak directions are dropped: the degeneracy measure reads its pose blocks.
  Covariance information = Covariance::Zero();
  int dropped_directions = 0;  // weak directions left to the prior in the last iteration
};

// With a consider block, the update uses its uncertainty and correlation for rows with a
// consider_jacobian (Schmidt-Kalman: the state's posterior is the one of the joint update) and
// leaves it unchanged, except for its cross-covariance with the state, which it updates.
UpdateResult iterated_update(State& x, Covariance& P, MeasurementModel& model,
                             const IteratedUpdateOptions& options,
                             ConsiderBlock* consider = nullptr);

}  // namespace livgo::esikf
