#include <gtest/gtest.h>

#include <cmath>

#include "core/gnss.hpp"
#include "core/image.hpp"
#include "core/lidar.hpp"
#include "core/state.hpp"

namespace livgo {
namespace {

TEST(SatelliteId, ParsesAndPrintsRinexNames) {
  for (const char* name : {"G01", "R24", "E11", "C30", "J02", "S20", "I05"}) {
    const auto id = SatelliteId::parse(name);
    ASSERT_TRUE(id) << name;
    EXPECT_EQ(id->to_string(), name);
  }
  EXPECT_EQ(SatelliteId::parse("S20")->prn, 20);
  EXPECT_EQ(SatelliteId::parse("G5")->to_string(), "G05");
  for (const char* bad : {"", "G", "X01", "G0x", "G00", "G12345"})
    EXPECT_FALSE(SatelliteId::parse(bad)) << bad;
}

TEST(SatelliteId, ClockSystems) {
  EXPECT_EQ(clock_system_of(GnssSystem::qzss), ClockSystem::gps);
  EXPECT_EQ(clock_system_of(GnssSystem::beidou), ClockSystem::beidou);
  EXPECT_FALSE(clock_system_of(GnssSystem::sbas));
}

TEST(GnssObservation, MissingObservablesAreNaN) {
  GnssObservation o;
  EXPECT_TRUE(std::isnan(o.pseudorange_m));
  EXPECT_TRUE(std::isnan(o.doppler_hz));
  EXPECT_TRUE(std::isnan(o.wavelength_m()));
  o.frequency_hz = 1575.42e6;
  EXPECT_NEAR(o.wavelength_m(), 0.190293672798, 1e-12);
}

TEST(LidarScan, EndIsLastPointTime) {
  LidarScan scan;
  scan.start = Time::from_seconds(100.0);
  scan.points.resize(3);
  scan.points[0].time_offset = 0.0f;
  scan.points[1].time_offset = 0.1f;
  scan.points[2].time_offset = 0.05f;
  EXPECT_NEAR(scan.end().seconds(), 100.1, 1e-6);
}

TEST(Image, ValidChecksBufferSize) {
  Image image;
  image.width = 4;
  image.height = 2;
  image.encoding = PixelEncoding::rgb8;
  image.pixels.resize(24);
  EXPECT_TRUE(image.valid());
  image.pixels.resize(23);
  EXPECT_FALSE(image.valid());
}

TEST(NavState, ErrorStateDimensionIs26) {
  // R p v bg ba (5 x 3) + gravity on S2 (2) + inverse exposure (1) + 4 clocks + drift + map
  // offset (3).
  EXPECT_EQ(NavState::kErrorDim, 5 * 3 + 2 + 1 + kNumClockSystems + 1 + 3);
  NavState s;
  s.p = {1, 2, 3};
  EXPECT_TRUE(s.pose().isometry().translation().isApprox(s.p));
}

}  // namespace
}  // namespace livgo
