#pragma once
// The simulator's GNSS stage: the generated constellation, the receiver simulator, and the
// world's lines of sight (buildings block, foliage attenuates, walls cause multipath), with the
// bag and RINEX outputs of the same data.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "core/geodesy/enu_frame.hpp"
#include "core/rig.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "rosmsg/bag_writer.hpp"
#include "sim/gnss_constellation.hpp"
#include "sim/gnss_simulator.hpp"
#include "sim/scenario_world.hpp"
#include "sim/trajectory.hpp"

namespace livgo::sim {

class GnssStage {
 public:
  struct EpochResult {
    GnssEpoch epoch;
    bool written = false;  // at least one observation
    int tracked_satellites = 0;
    int nlos_satellites = 0;
    // Every satellite received only by a reflection (natural or injected) and its extra path.
    std::vector<std::pair<SatelliteId, double>> nlos;
    int multipath_satellites = 0;  // a reflecting surface within the multipath range
    int foliage_satellites = 0;
    double receiver_clock_bias_s = 0.0;  // truth: signals received at GPST tag - bias
    double receiver_clock_drift_sps = 0.0;
  };

  GnssStage(const GnssSimOptions& options, const ScenarioWorld& scene, const geo::EnuFrame& enu,
            Time start_gpst, double duration_s, const Eigen::Vector3d& lever_arm,
            std::uint64_t seed);

  // Every ephemeris and the Klobuchar parameters, all recorded at `record_unix_ns` (as if the
  // receiver had decoded them just before the log starts).
  void write_navigation_messages(rosmsg::BagWriter& bag, const RigTopics& topics,
                                 std::int64_t record_unix_ns) const;

  // The epoch with time tag start + t (t: scenario seconds) for the body state at t.
  EpochResult epoch(double t, const KinematicState& body);

  // gnss.obs (every epoch so far) and gnss.nav, RINEX 3.04.
  void write_rinex(const std::string& obs_path, const std::string& nav_path) const;

 private:
  // The options' injected outages and NLOS (scenario seconds t).
  void apply_injections(double t, GnssSimEpoch& sim, EpochResult& result) const;
  LineOfSight line_of_sight(const Eigen::Vector3d& antenna_enu,
                            const Eigen::Vector3d& satellite_ecef, int* foliage_crossings) const;
  double nearest_wall_m(const Eigen::Vector3d& antenna_enu) const;

  GnssSimOptions options_;
  const ScenarioWorld& scene_;
  const geo::EnuFrame& enu_;
  Time start_;
  Eigen::Vector3d lever_arm_;
  GnssConstellation constellation_;
  std::shared_ptr<const rtk::Navigation> navigation_;
  std::unique_ptr<GnssSimulator> simulator_;
  std::vector<GnssEpoch> epochs_;
  Eigen::Vector3d approx_position_ecef_ = Eigen::Vector3d::Zero();
};

}  // namespace livgo::sim
