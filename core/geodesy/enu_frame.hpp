#pragma once
// WGS84 geodesy through GeographicLib: geodetic <-> ECEF <-> a local East-North-Up frame at a
// geodetic origin. Used by the simulator, the GNSS engine, evaluation and the exporters.
#include <Eigen/Core>
#include <memory>

namespace livgo::geo {

struct Geodetic {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;  // ellipsoidal
};

Eigen::Vector3d geodetic_to_ecef(const Geodetic& g);
Geodetic ecef_to_geodetic(const Eigen::Vector3d& ecef);

// R such that v_enu = R * v_ecef for the local level frame at (lat, lon).
Eigen::Matrix3d rotation_enu_from_ecef(double latitude_deg, double longitude_deg);

// An ENU frame at a fixed geodetic origin (exact, not a flat-earth approximation).
class EnuFrame {
 public:
  explicit EnuFrame(const Geodetic& origin);

  const Geodetic& origin() const { return origin_; }
  const Eigen::Vector3d& origin_ecef() const { return origin_ecef_; }
  // Rotation of ECEF vectors into this frame's axes at the origin.
  const Eigen::Matrix3d& rotation_from_ecef() const { return R_enu_ecef_; }

  Eigen::Vector3d to_ecef(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d from_ecef(const Eigen::Vector3d& ecef) const;
  Geodetic to_geodetic(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d from_geodetic(const Geodetic& g) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d R_enu_ecef_;
};

}  // namespace livgo::geo
