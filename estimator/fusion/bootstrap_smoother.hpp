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
//
// A GNSS-only position's error is mostly slow (code multipath, atmosphere: decimetres that
// move over tens of seconds) with little epoch-to-epoch noise (the filter's Doppler and TDCP):
// a misfit observes the correction plus a slowly walking bias, per axis, whose level the fixes
// leave to the end's join (it is what the GNSS-only filter is off by). Treated as white, at
// the filter's metre-level sigma, the fixes could only average over seconds and the odometry's
// dead-reckoned wobble passed through (open field: 0.6 m in 2 s).
//
// The odometry's variance says nothing of a scale error: the urban drive's launch (a small map,
// 1300-11000 m^-2 along the street) read the speed 2.5 % low for 6 s, 0.9 m, while the filter's
// variance barely grew. So the correction also grows by a scale error of the odometry's own
// displacement, per axis (c_k = c_{k-1} + s_{k-1} * displacement_k). The scale error is zero
// at the start and random-walks with the distance travelled on frames whose LiDAR information
// is weak; the fixes' trend over the distance driven reads it. Only there: the campus square
// (7e4-2e5 m^-2) holds its scale, and a scale free there followed the fixes' slow drift (0.19 m
// at the start).
#include <Eigen/Core>
#include <vector>

namespace livgo::fusion {

struct SpanNode {
  double t_s = 0.0;  // increasing
  // Per ENU axis: how much the odometry's position variance grew since the previous node, m^2
  // (ignored for the first node).
  Eigen::Vector3d drift_variance = Eigen::Vector3d::Zero();
  // The odometry's displacement since the previous node, ENU, m (ignored for the first node).
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
  // The LiDAR's smoothed position lambda_min on this frame, m^-2 (DegeneracyMeasure).
  double lidar_information = 0.0;
};

struct SpanFix {
  double t_s = 0.0;
  Eigen::Vector3d misfit = Eigen::Vector3d::Zero();    // GNSS position - odometry's, ENU, m
  Eigen::Vector3d variance = Eigen::Vector3d::Ones();  // of the GNSS position, per axis, m^2
};

struct SpanSmootherOptions {
  // The fixes' error from epoch to epoch (white), m; never more than the fix's own sigma.
  double fix_noise_m = 0.05;
  // How fast their slow error moves, m/sqrt(s); a fix whose variance grew (the GNSS filter
  // re-initialised, a gap) frees the slow error by that growth too. Negative: no slow part,
  // each fix white at its own variance (the first version).
  double fix_bias_walk_m_per_sqrt_s = 0.03;
  // The odometry's scale error walks at this rate per metre travelled, 1/sqrt(m), on the
  // nodes whose lidar_information is below weak_lidar_information (0: no scale state). Per
  // metre, not per second: standing still (lambda_min 0 before the first scans move) frees
  // nothing. 0.004: 2.5 % over the launch's 40 m.
  double odometry_scale_walk_per_sqrt_m = 0.004;
  double weak_lidar_information = 20000.0;
};

// One correction per node. A fix counts at the node nearest in time, when within `max_gap_s`.
// `end_correction` (variance `end_variance`) applies at the last node.
std::vector<Eigen::Vector3d> smooth_span_corrections(const std::vector<SpanNode>& nodes,
                                                     const std::vector<SpanFix>& fixes,
                                                     const Eigen::Vector3d& end_correction,
                                                     double end_variance, double max_gap_s,
                                                     const SpanSmootherOptions& options = {});

}  // namespace livgo::fusion
