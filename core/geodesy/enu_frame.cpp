#include "core/geodesy/enu_frame.hpp"

#include <GeographicLib/Geocentric.hpp>

#include <cmath>

namespace livgo::geo {

namespace {
const GeographicLib::Geocentric& wgs84() { return GeographicLib::Geocentric::WGS84(); }
}  // namespace

Eigen::Vector3d geodetic_to_ecef(const Geodetic& g) {
  Eigen::Vector3d x;
  wgs84().Forward(g.latitude_deg, g.longitude_deg, g.height_m, x.x(), x.y(), x.z());
  return x;
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d& ecef) {
  Geodetic g;
  wgs84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.latitude_deg, g.longitude_deg, g.height_m);
  return g;
}

Eigen::Matrix3d rotation_enu_from_ecef(double latitude_deg, double longitude_deg) {
  const double lat = latitude_deg * M_PI / 180.0, lon = longitude_deg * M_PI / 180.0;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d R;
  R << -so, co, 0.0,  //
      -sl * co, -sl * so, cl,  //
      cl * co, cl * so, sl;
  return R;
}

EnuFrame::EnuFrame(const Geodetic& origin)
    : origin_(origin),
      origin_ecef_(geodetic_to_ecef(origin)),
      R_enu_ecef_(rotation_enu_from_ecef(origin.latitude_deg, origin.longitude_deg)) {}

Eigen::Vector3d EnuFrame::to_ecef(const Eigen::Vector3d& enu) const {
  return origin_ecef_ + R_enu_ecef_.transpose() * enu;
}

Eigen::Vector3d EnuFrame::from_ecef(const Eigen::Vector3d& ecef) const {
  return R_enu_ecef_ * (ecef - origin_ecef_);
}

Geodetic EnuFrame::to_geodetic(const Eigen::Vector3d& enu) const {
  return ecef_to_geodetic(to_ecef(enu));
}

Eigen::Vector3d EnuFrame::from_geodetic(const Geodetic& g) const {
  return from_ecef(geodetic_to_ecef(g));
}

}  // namespace livgo::geo
