#include "pipeline/batch_ionosphere.hpp"

#include "core/rtklib/navigation.hpp"
#include "ingest/merged_stream.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/ubx_source.hpp"

namespace livgo::pipeline {

BatchIonosphere::BatchIonosphere(const gnss::IonosphereLevellerOptions& options,
                                 const gnss::SppOptions& spp, const std::string& bag_path,
                                 ingest::RosbagSourceOptions bag_options,
                                 const std::vector<std::string>& obs_paths,
                                 const std::vector<std::string>& ubx_paths,
                                 const rtk::Navigation* navigation)
    : leveller_(options, spp) {
  // GNSS only: the scans and images are most of a bag's reading cost.
  bag_options.topics.imu.clear();
  bag_options.topics.lidar.clear();
  bag_options.topics.camera.clear();
  bag_options.topics.gnss_fix.clear();
  auto gnss_stream = [&] {
    ingest::MergedStream stream;
    if (obs_paths.empty() && ubx_paths.empty()) {
      stream.add(std::make_unique<ingest::RosbagSource>(bag_path, bag_options));
    } else {
      for (const auto& obs : obs_paths) {
        stream.add(std::make_unique<ingest::RinexObsSource>(obs, navigation));
      }
      for (const auto& ubx : ubx_paths) stream.add(std::make_unique<ingest::UbxSource>(ubx));
    }
    return stream;
  };
  // Two reads, not one kept in memory (an hour of 10 Hz epochs is hundreds of MB): the
  // ephemerides first (group delays, GLONASS channels), then the epochs through the leveller.
  if (navigation) {
    // A copy of the navigation files' set (the run moves that one into the estimator).
    navigation_ = std::make_unique<rtk::Navigation>(rtk::make_navigation(
        rtk::kepler_ephemerides(*navigation), rtk::glonass_ephemerides(*navigation),
        rtk::klobuchar_parameters(*navigation)));
  } else {
    std::vector<rtk::KeplerEphemeris> kepler;
    std::vector<rtk::GlonassEphemeris> glonass;
    rtk::KlobucharParameters klobuchar{};
    ingest::MergedStream stream = gnss_stream();
    while (auto msg = stream.next()) {
      if (auto* e = std::get_if<rtk::KeplerEphemeris>(&msg->data)) {
        kepler.push_back(*e);
      } else if (auto* g = std::get_if<rtk::GlonassEphemeris>(&msg->data)) {
        glonass.push_back(*g);
      } else if (auto* i = std::get_if<ingest::IonoParameters>(&msg->data)) {
        klobuchar = i->klobuchar;
      }
    }
    navigation_ =
        std::make_unique<rtk::Navigation>(rtk::make_navigation(kepler, glonass, klobuchar));
  }
  gnss::IonosphereLeveller first(options, spp);
  ingest::MergedStream stream = gnss_stream();
  while (auto msg = stream.next()) {
    if (const auto* epoch = std::get_if<GnssEpoch>(&msg->data)) {
      first.observe(*epoch, *navigation_);
      ++epochs_;
    }
  }
  leveller_.use_final_levels(first.final_levels());
  arcs_ = first.arcs_levelled();
}

}  // namespace livgo::pipeline
