#include "pipeline/batch_ionosphere.hpp"

#include "core/rtklib/navigation.hpp"
#include "ingest/merged_stream.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/ubx_source.hpp"

namespace livgo::pipeline {

BatchIonosphere::BatchIonosphere(const gnss::IonosphereLevellerOptions& options,
                                 const std::string& bag_path,
                                 ingest::RosbagSourceOptions bag_options,
                                 const std::vector<std::string>& obs_paths,
                                 const std::vector<std::string>& ubx_paths,
                                 const rtk::Navigation* navigation)
    : leveller_(options) {
  ingest::MergedStream stream;
  if (obs_paths.empty() && ubx_paths.empty()) {
    // GNSS only: the scans and images are most of a bag's reading cost.
    bag_options.topics.imu.clear();
    bag_options.topics.lidar.clear();
    bag_options.topics.camera.clear();
    bag_options.topics.gnss_fix.clear();
    stream.add(std::make_unique<ingest::RosbagSource>(bag_path, bag_options));
  } else {
    for (const auto& obs : obs_paths)
      stream.add(std::make_unique<ingest::RinexObsSource>(obs, navigation));
    for (const auto& ubx : ubx_paths) stream.add(std::make_unique<ingest::UbxSource>(ubx));
  }
  std::vector<GnssEpoch> epochs;
  std::vector<rtk::KeplerEphemeris> kepler;
  std::vector<rtk::GlonassEphemeris> glonass;
  rtk::KlobucharParameters klobuchar{};
  while (auto msg = stream.next()) {
    if (auto* epoch = std::get_if<GnssEpoch>(&msg->data)) {
      epochs.push_back(std::move(*epoch));
    } else if (auto* e = std::get_if<rtk::KeplerEphemeris>(&msg->data)) {
      kepler.push_back(*e);
    } else if (auto* g = std::get_if<rtk::GlonassEphemeris>(&msg->data)) {
      glonass.push_back(*g);
    } else if (auto* i = std::get_if<ingest::IonoParameters>(&msg->data)) {
      klobuchar = i->klobuchar;
    }
  }
  // A copy of the navigation files' set (the run moves that one into the estimator).
  navigation_ = std::make_unique<rtk::Navigation>(
      navigation ? rtk::make_navigation(rtk::kepler_ephemerides(*navigation),
                                        rtk::glonass_ephemerides(*navigation),
                                        rtk::klobuchar_parameters(*navigation))
                 : rtk::make_navigation(kepler, glonass, klobuchar));
  gnss::IonosphereLeveller first(options);
  for (GnssEpoch& epoch : epochs) first.annotate(epoch, *navigation_);
  leveller_.use_final_levels(first.final_levels());
  epochs_ = static_cast<int>(epochs.size());
  arcs_ = first.arcs_levelled();
}

}  // namespace livgo::pipeline
