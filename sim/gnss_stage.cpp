#include "sim/gnss_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/rtklib/navigation.hpp"
#include "core/rtklib/rinex_writer.hpp"

namespace livgo::sim {

namespace {
constexpr double kFoliageCn0PenaltyDb = 6.0;  // per tree crown the signal crosses
constexpr int kMaxFoliageCrossings = 4;
}  // namespace

GnssStage::GnssStage(const GnssSimOptions& options, const ScenarioWorld& scene,
                     const geo::EnuFrame& enu, Time start_gpst, double duration_s,
                     const Eigen::Vector3d& lever_arm, std::uint64_t seed)
    : options_(options), scene_(scene), enu_(enu), start_(start_gpst), lever_arm_(lever_arm) {
  options_.seed = static_cast<long long>(seed);
  GnssConstellationOptions constellation;
  constellation.systems = options_.systems;
  constellation.seed = static_cast<long long>(seed);
  constellation.epoch = start_gpst.add_seconds(-start_gpst.leap_seconds()).to_iso_gpst() + "Z";
  constellation.duration_s = duration_s + 60.0;
  constellation_ = generate_constellation(constellation);
  navigation_ = std::make_shared<const rtk::Navigation>(rtk::make_navigation(
      constellation_.kepler, constellation_.glonass, constellation_.klobuchar));
  simulator_ = std::make_unique<GnssSimulator>(options_, navigation_);
  approx_position_ecef_ = enu_.origin_ecef();
}

void GnssStage::write_navigation_messages(rosmsg::BagWriter& bag, const RigTopics& topics,
                                          std::int64_t record_unix_ns) const {
  std::int64_t stamp = record_unix_ns;
  bag.write_iono(topics.gnss_iono, constellation_.klobuchar, stamp);
  for (const auto& eph : constellation_.kepler) bag.write_ephemeris(topics.gnss_ephem, eph, ++stamp);
  for (const auto& eph : constellation_.glonass)
    bag.write_glonass_ephemeris(topics.gnss_glo_ephem, eph, ++stamp);
}

double GnssStage::nearest_wall_m(const Eigen::Vector3d& antenna_enu) const {
  // Horizontal rays around the antenna: the nearest facade is what reflects.
  double nearest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4.0;
    const Hit hit = scene_.world.cast(antenna_enu, {std::cos(a), std::sin(a), 0.05}, 0.2,
                                      options_.multipath_max_distance_m);
    if (!hit.valid()) continue;
    if (std::find(scene_.foliage_materials.begin(), scene_.foliage_materials.end(),
                  hit.material) != scene_.foliage_materials.end())
      continue;
    nearest = std::min(nearest, hit.distance);
  }
  return nearest;
}

LineOfSight GnssStage::line_of_sight(const Eigen::Vector3d& antenna_enu,
                                     const Eigen::Vector3d& satellite_ecef,
                                     int* foliage_crossings) const {
  const Eigen::Vector3d direction =
      (enu_.rotation_from_ecef() * (satellite_ecef - enu_.to_ecef(antenna_enu))).normalized();
  LineOfSight los;
  double from = 0.05;
  *foliage_crossings = 0;
  // Walk along the ray through tree crowns (they attenuate); anything else blocks.
  for (int i = 0; i < 2 * kMaxFoliageCrossings + 2; ++i) {
    const Hit hit = scene_.world.cast(antenna_enu, direction, from, 5000.0);
    if (!hit.valid()) break;
    const bool foliage = std::find(scene_.foliage_materials.begin(), scene_.foliage_materials.end(),
                                   hit.material) != scene_.foliage_materials.end();
    if (!foliage) {
      los.blocked = true;
      break;
    }
    if (hit.normal.dot(direction) < 0) ++*foliage_crossings;  // entering a crown
    from = hit.distance + 1e-3;
  }
  return los;
}

void GnssStage::apply_injections(double t, GnssSimEpoch& sim, EpochResult& result) const {
  const auto& out = options_.outages;
  for (size_t i = 0; i + 1 < out.size(); i += 2) {
    if (t >= out[i] && t < out[i + 1]) {
      sim.epoch.observations.clear();
      result.tracked_satellites = 0;
      return;
    }
  }
  const auto& inj = options_.nlos_injections;
  for (size_t i = 0; i + 3 < inj.size(); i += 4) {
    if (!(t >= inj[i] && t < inj[i + 1])) continue;
    const double extra = inj[i + 2];
    const int every = std::max(1, static_cast<int>(std::lround(1.0 / inj[i + 3])));
    // The tracked satellites in number order; every k-th one is reflected.
    std::vector<SatelliteId> sats;
    for (const auto& o : sim.epoch.observations) {
      if (std::find(sats.begin(), sats.end(), o.sat) == sats.end()) sats.push_back(o.sat);
    }
    std::sort(sats.begin(), sats.end());
    for (size_t k = 0; k < sats.size(); ++k) {
      if (static_cast<int>(k) % every != 0) continue;
      ++result.nlos_satellites;
      auto known = std::find_if(result.nlos.begin(), result.nlos.end(),
                                [&](const auto& n) { return n.first == sats[k]; });
      if (known == result.nlos.end()) {
        result.nlos.emplace_back(sats[k], extra);
      } else {
        known->second += extra;
      }
      for (auto& o : sim.epoch.observations) {
        if (o.sat != sats[k]) continue;
        o.pseudorange_m += extra;
        const double lambda = o.wavelength_m();
        if (std::isfinite(lambda)) o.carrier_phase_cycles += extra / lambda;
      }
    }
  }
}

GnssStage::EpochResult GnssStage::epoch(double t, const KinematicState& body) {
  const Eigen::Vector3d antenna_enu = body.p + body.R * lever_arm_;
  const Eigen::Vector3d antenna_velocity_enu = body.v + body.R * body.omega.cross(lever_arm_);
  const Eigen::Vector3d antenna_ecef = enu_.to_ecef(antenna_enu);
  const Eigen::Vector3d velocity_ecef = enu_.rotation_from_ecef().transpose() * antenna_velocity_enu;
  const double wall = nearest_wall_m(antenna_enu);
  // Under a roof no reflection reaches the antenna: blocked satellites are lost, not NLOS.
  const Hit roof = scene_.world.cast(antenna_enu, Eigen::Vector3d::UnitZ(), 0.05, 100.0);
  const bool covered =
      roof.valid() && std::find(scene_.foliage_materials.begin(), scene_.foliage_materials.end(),
                                roof.material) == scene_.foliage_materials.end();

  std::vector<std::pair<Eigen::Vector3d, int>> crossings;  // per satellite asked about
  const VisibilityFunction visibility = [&](const Eigen::Vector3d&,
                                            const Eigen::Vector3d& satellite_ecef) {
    int n = 0;
    LineOfSight los = line_of_sight(antenna_enu, satellite_ecef, &n);
    los.wall_distance_m = wall;
    los.reflection_possible = !covered;
    crossings.emplace_back(satellite_ecef, n);
    return los;
  };
  GnssSimEpoch sim = simulator_->simulate(start_.add_seconds(t), antenna_ecef, velocity_ecef,
                                          visibility);
  EpochResult result;
  result.receiver_clock_bias_s = sim.truth.receiver_clock_bias_s;
  result.receiver_clock_drift_sps = sim.truth.receiver_clock_drift_sps;
  // Foliage: C/N0 drops per crossed crown (the receiver still tracks, with weaker signal).
  for (const auto& s : sim.truth.satellites) {
    if (!s.received) continue;
    ++result.tracked_satellites;
    result.nlos_satellites += s.nlos;
    if (s.nlos) result.nlos.emplace_back(s.sat, s.nlos_extra_path_m);
    result.multipath_satellites += s.wall_distance_m < options_.multipath_max_distance_m;
    int n = 0;
    for (const auto& [position, count] : crossings)
      if ((position - s.satellite_ecef).norm() < 1.0) n = count;
    if (n == 0) continue;
    ++result.foliage_satellites;
    for (auto& o : sim.epoch.observations)
      if (o.sat == s.sat) o.cn0_dbhz -= kFoliageCn0PenaltyDb * std::min(n, kMaxFoliageCrossings);
  }
  apply_injections(t, sim, result);
  result.written = !sim.epoch.observations.empty();
  result.epoch = sim.epoch;
  if (result.written) epochs_.push_back(sim.epoch);
  return result;
}

void GnssStage::write_rinex(const std::string& obs_path, const std::string& nav_path) const {
  rtk::write_rinex_nav(nav_path, *navigation_);
  if (epochs_.empty()) {  // a log that never saw the sky (RINEX needs at least one epoch)
    spdlog::warn("no GNSS epoch had observations: {} not written", obs_path);
    return;
  }
  rtk::ObservationFile file;
  file.station.marker_name = "LIVGO_SIM";
  file.station.receiver_type = "LIVGO SIM (U-BLOX F9P LIKE)";
  file.station.antenna_type = "SIM";
  file.station.approx_position_ecef = approx_position_ecef_;
  file.epochs = epochs_;
  rtk::write_rinex_obs(obs_path, file);
}

}  // namespace livgo::sim
