#pragma once
// Georeferenced trajectories for GIS tools: KML (Google Earth) and GeoJSON (RFC 7946:
// longitude, latitude, height order, WGS84), from ENU poses and the frame's origin.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/geodesy/enu_frame.hpp"

namespace livgo::pipeline {

struct GeoTrackPoint {
  double t_gpst_s = 0.0;
  Eigen::Vector3d enu = Eigen::Vector3d::Zero();
};

// One LineString of the track (thinned to one point per `min_spacing_m` of travel, the last
// point always kept). Throws Error when the file cannot be written.
void write_kml(const std::string& path, const std::string& name, const geo::EnuFrame& frame,
               const std::vector<GeoTrackPoint>& track, double min_spacing_m = 0.5);
void write_geojson(const std::string& path, const std::string& name, const geo::EnuFrame& frame,
                   const std::vector<GeoTrackPoint>& track, double min_spacing_m = 0.5);

}  // namespace livgo::pipeline
