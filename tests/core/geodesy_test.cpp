#include "core/geodesy/enu_frame.hpp"

#include <gtest/gtest.h>

namespace livgo::geo {
namespace {

TEST(Geodesy, SurveyedStationRoundTrip) {
  // GEONET 0759's surveyed ECEF position (see ../shared/data/README.md).
  const Eigen::Vector3d ecef(-3976219.5082, 3382372.5671, 3652512.9849);
  const Geodetic g = ecef_to_geodetic(ecef);
  EXPECT_NEAR(g.latitude_deg, 35.1, 0.5);
  EXPECT_NEAR(g.longitude_deg, 139.6, 0.5);
  EXPECT_LT((geodetic_to_ecef(g) - ecef).norm(), 1e-6);
}

TEST(Geodesy, EnuAxesPointEastNorthUp) {
  const EnuFrame frame(Geodetic{35.13469901, 136.97757549, 104.8626});
  EXPECT_LT(frame.from_ecef(frame.origin_ecef()).norm(), 1e-9);
  // 100 m up along the ellipsoid normal.
  const Geodetic up{35.13469901, 136.97757549, 204.8626};
  EXPECT_LT((frame.from_geodetic(up) - Eigen::Vector3d(0, 0, 100)).norm(), 1e-6);
  // A point 0.001 deg north is about 111 m north, no east component.
  const Eigen::Vector3d north = frame.from_geodetic(Geodetic{35.13569901, 136.97757549, 104.8626});
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  EXPECT_NEAR(north.y(), 110.9, 0.3);
  EXPECT_LT(north.z(), 0.0);  // the ellipsoid curves away below the tangent plane
  const Eigen::Vector3d p(123.4, -567.8, 9.1);
  EXPECT_LT((frame.from_ecef(frame.to_ecef(p)) - p).norm(), 1e-8);
  EXPECT_TRUE((frame.rotation_from_ecef() * frame.rotation_from_ecef().transpose())
                  .isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

}  // namespace
}  // namespace livgo::geo
