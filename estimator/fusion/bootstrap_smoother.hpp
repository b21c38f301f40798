#pragma once
// The trajectory of the span before the georeference, in ENU. The odometry runs alone there,
// and E_T_G re-expresses its trajectory, which is only as good as the odometry's shape: where
// the LiDAR is weak (flat ground, the first seconds of a flight) the shape is dead reckoning,
// and the bootstrap's GNSS-only positions say where the rig went. The correction added to the
// span's positions is a random walk per ENU axis, smoothed (Rauch-Tung-Striebel) over the
// span: its variance grows from node to node by the growth of the filter's own position
// variance (nothing where the LiDAR holds the pose, metres where it dead-reckons), it observes
// the GNSS positions' misfits, and it ends at the correction the state itself got at the
// georeference (condition_on_fix), so that the span joins what follows.
#include <Eigen/Core>
#include <vector>

namespace livgo::fusion {

struct SpanNode {
  double t_s = 0.0;  // increasing
  // Per ENU axis: how much the odometry's position variance grew since the previous node, m^2
  // (ignored for the first node).
  Eigen::Vector3d drift_variance = Eigen::Vector3d::Zero();
};

struct SpanFix {
  double t_s = 0.0;
  Eigen::Vector3d misfit = Eigen::Vector3d::Zero();    // GNSS position - odometry's, ENU, m
  Eigen::Vector3d variance = Eigen::Vector3d::Ones();  // of the GNSS position, per axis, m^2
};

// One correction per node. A fix counts at the node nearest in time, when within `max_gap_s`.
// `end_correction` (variance `end_variance`) applies at the last node.
std::vector<Eigen::Vector3d> smooth_span_corrections(const std::vector<SpanNode>& nodes,
                                                     const std::vector<SpanFix>& fixes,
                                                     const Eigen::Vector3d& end_correction,
                                                     double end_variance, double max_gap_s);

}  // namespace livgo::fusion
