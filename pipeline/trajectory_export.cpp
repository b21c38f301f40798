#include "pipeline/trajectory_export.hpp"

#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace livgo::pipeline {

namespace {

std::vector<geo::Geodetic> thinned(const geo::EnuFrame& frame,
                                   const std::vector<GeoTrackPoint>& track, double spacing) {
  std::vector<geo::Geodetic> out;
  Eigen::Vector3d last = Eigen::Vector3d::Constant(1e30);
  for (size_t i = 0; i < track.size(); ++i) {
    const bool final_point = i + 1 == track.size();
    if (!final_point && (track[i].enu - last).norm() < spacing) continue;
    last = track[i].enu;
    out.push_back(frame.to_geodetic(track[i].enu));
  }
  return out;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

void write_kml(const std::string& path, const std::string& name, const geo::EnuFrame& frame,
               const std::vector<GeoTrackPoint>& track, double min_spacing_m) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!file) throw Error(path + ": cannot write");
  std::FILE* f = file.get();
  std::fprintf(f,
               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n"
               "<name>%s</name>\n<Placemark>\n<name>%s</name>\n"
               "<LineString>\n<altitudeMode>absolute</altitudeMode>\n<coordinates>\n",
               xml_escape(name).c_str(), xml_escape(name).c_str());
  for (const auto& g : thinned(frame, track, min_spacing_m)) {
    std::fprintf(f, "%.9f,%.9f,%.3f\n", g.longitude_deg, g.latitude_deg, g.height_m);
  }
  std::fprintf(f, "</coordinates>\n</LineString>\n</Placemark>\n</Document>\n</kml>\n");
  if (std::ferror(f)) throw Error(path + ": write failed");
}

void write_geojson(const std::string& path, const std::string& name, const geo::EnuFrame& frame,
                   const std::vector<GeoTrackPoint>& track, double min_spacing_m) {
  nlohmann::json coordinates = nlohmann::json::array();
  for (const auto& g : thinned(frame, track, min_spacing_m)) {
    coordinates.push_back({g.longitude_deg, g.latitude_deg, g.height_m});
  }
  nlohmann::json feature = {
      {"type", "Feature"},
      {"properties",
       {{"name", name},
        {"start_gpst_s", track.empty() ? 0.0 : track.front().t_gpst_s},
        {"end_gpst_s", track.empty() ? 0.0 : track.back().t_gpst_s}}},
      {"geometry", {{"type", "LineString"}, {"coordinates", coordinates}}}};
  const nlohmann::json collection = {{"type", "FeatureCollection"}, {"features", {feature}}};
  std::ofstream out(path);
  out.precision(12);
  out << collection.dump() << "\n";
  if (!out) throw Error(path + ": write failed");
}

}  // namespace livgo::pipeline
