#include "core/rtklib/rtklib_adapter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.hpp"
#include "tests/test_data.hpp"

namespace livgo {
namespace {

TEST(RtklibAdapter, StructSizesMatchDebianBuild) {
  // These fail when rtklib.h was compiled with other flags than Debian's libRTKLib.so.
  const auto sizes = rtk::struct_sizes();
  EXPECT_EQ(sizes.obsd_t, 216u);
  EXPECT_EQ(sizes.prcopt_t, 5176u);
  EXPECT_EQ(sizes.maxsat, 221);
  EXPECT_EQ(rtk::library_version(), "2.4.3 b34");
}

TEST(RtklibAdapter, GTimeRoundTrip) {
  const Time t = Time::from_week_tow(1316, 518400.25);
  const rtk::GTime g = rtk::to_gtime(t);
  EXPECT_EQ(g.time, 315964800LL + 1316LL * 604800 + 518400);
  EXPECT_DOUBLE_EQ(g.sec, 0.25);
  EXPECT_EQ(rtk::from_gtime(g), t);
}

TEST(RtklibAdapter, SatelliteNumbers) {
  for (const char* name : {"G01", "G32", "R01", "R27", "E01", "E36", "C01", "J01", "J02", "S20", "I01"}) {
    const auto id = SatelliteId::parse(name);
    const int n = rtk::satellite_number(*id);
    ASSERT_GT(n, 0) << name;
    const auto back = rtk::satellite_id(n);
    ASSERT_TRUE(back) << name;
    EXPECT_EQ(*back, *id) << name;
  }
  EXPECT_EQ(rtk::satellite_number(SatelliteId{GnssSystem::gps, 1}), 1);
  EXPECT_FALSE(rtk::satellite_id(0));
}

TEST(RtklibAdapter, GeonetRinex2ObservationFile) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const auto nav = rtk::read_rinex_nav({test::shared_data("gnss/geonet_0759_static/07590920.05n")});
  EXPECT_GT(nav.num_ephemerides(), 0u);
  const auto file =
      rtk::read_rinex_obs(test::shared_data("gnss/geonet_0759_static/07590920.05o"), &nav);
  ASSERT_EQ(file.epochs.size(), 120u);
  // 2005-04-02 00:00:00 to 00:59:30 GPST at 30 s. The receiver steers its clock in 1 ms
  // steps, so the epoch tags wander up to 5 ms from the nominal grid (00:59:30.005 at the end).
  EXPECT_EQ(file.epochs.front().t, Time::from_gpst_calendar(2005, 4, 2, 0, 0, 0));
  EXPECT_EQ(file.epochs.back().t, Time::from_gpst_calendar(2005, 4, 2, 0, 59, 30.005));
  for (size_t i = 1; i < file.epochs.size(); ++i)
    EXPECT_NEAR(diff_seconds(file.epochs[i].t, file.epochs[i - 1].t), 30.0, 0.0011);
  // Surveyed position from the header.
  EXPECT_NEAR(file.station.approx_position_ecef.x(), -3976219.5082, 1e-4);
  EXPECT_NEAR(file.station.approx_position_ecef.z(), 3652512.9849, 1e-4);

  std::set<std::string> codes;
  size_t gps_l1 = 0;
  for (const auto& o : file.epochs.front().observations) {
    EXPECT_EQ(o.sat.system, GnssSystem::gps);
    codes.insert(o.code_string());
    if (o.code_string() == "1C") {
      ++gps_l1;
      EXPECT_NEAR(o.frequency_hz, 1575.42e6, 1.0);
      EXPECT_GT(o.pseudorange_m, 1.9e7);  // GPS ranges are 20,000-26,000 km
      EXPECT_LT(o.pseudorange_m, 2.7e7);
      EXPECT_TRUE(std::isfinite(o.carrier_phase_cycles));
      EXPECT_TRUE(std::isnan(o.doppler_hz));  // no Doppler in these files
    }
  }
  EXPECT_GE(gps_l1, 5u);
  EXPECT_TRUE(codes.count("1C"));
  EXPECT_TRUE(codes.count("2W"));  // RINEX 2 "P2" of GPS is the Z-tracking code, 2W
}

TEST(RtklibAdapter, SeptentrioRinex3MultiGnss) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const auto nav = rtk::read_rinex_nav({test::shared_data("gnss/septentrio_static/base.nav")});
  EXPECT_GT(nav.num_glonass_ephemerides(), 0u);
  const auto file = rtk::read_rinex_obs(test::shared_data("gnss/septentrio_static/rover.obs"), &nav);
  EXPECT_EQ(file.epochs.size(), 301u);
  std::set<GnssSystem> systems;
  size_t with_doppler = 0, glonass_with_frequency = 0, glonass = 0;
  for (const auto& o : file.epochs[10].observations) {
    systems.insert(o.sat.system);
    with_doppler += std::isfinite(o.doppler_hz);
    if (o.sat.system == GnssSystem::glonass) {
      ++glonass;
      // FDMA: L1 1602 + k*0.5625 MHz, L2 1246 + k*0.4375 MHz, k in [-7, 6]
      const double k = o.code[0] == '1' ? (o.frequency_hz - 1602e6) / 0.5625e6
                                        : (o.frequency_hz - 1246e6) / 0.4375e6;
      glonass_with_frequency += o.frequency_hz > 0 && k >= -7.001 && k <= 6.001 &&
                                std::abs(k - std::round(k)) < 1e-6;
    }
    if (std::isfinite(o.cn0_dbhz)) {
      EXPECT_GT(o.cn0_dbhz, 0.0);
      EXPECT_LT(o.cn0_dbhz, 65.0);
    }
  }
  for (GnssSystem s : {GnssSystem::gps, GnssSystem::galileo, GnssSystem::glonass,
                       GnssSystem::beidou})
    EXPECT_TRUE(systems.count(s)) << system_letter(s);
  EXPECT_GT(with_doppler, 20u);
  EXPECT_GT(glonass, 0u);
  EXPECT_EQ(glonass_with_frequency, glonass);  // FDMA channels from the nav file
}

class RtklibBadInput : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& content) {
    const auto dir = std::filesystem::temp_directory_path() / "livgo_rtklib_test";
    std::filesystem::create_directories(dir);
    const auto path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(RtklibBadInput, MissingEmptyGarbageAndCompressedFilesAreNamed) {
  const std::string missing = "/nonexistent/rover.obs";
  EXPECT_EQ(error_of([&] { rtk::read_rinex_obs(missing); }), missing + ": cannot open file");
  const auto empty = write("empty.obs", "");
  EXPECT_EQ(error_of([&] { rtk::read_rinex_obs(empty); }), empty + ": file is empty");
  const auto garbage = write("garbage.obs", std::string(5000, 'x') + "\n\x01\x02\x03");
  EXPECT_NE(error_of([&] { rtk::read_rinex_obs(garbage); }).find(garbage + ": no observation"),
            std::string::npos);
  EXPECT_NE(error_of([&] { rtk::read_rinex_nav({garbage}); }).find(garbage + ": no broadcast"),
            std::string::npos);
  const auto gz = write("rover.obs.gz", "\x1f\x8b");
  EXPECT_NE(error_of([&] { rtk::read_rinex_obs(gz); }).find("decompress it first"),
            std::string::npos);
  EXPECT_NE(error_of([&] { rtk::read_rinex_obs("/tmp/*.obs"); }).find("wildcards"),
            std::string::npos);
}

TEST_F(RtklibBadInput, TruncatedHeaderIsRejected) {
  const auto truncated = write(
      "truncated.obs",
      "     2.10           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
      "     4    C1    L1    P2    L2                              # / TYPES OF OBSERV\n");
  EXPECT_NE(error_of([&] { rtk::read_rinex_obs(truncated); }).find("no observation epochs"),
            std::string::npos);
}

}  // namespace
}  // namespace livgo
