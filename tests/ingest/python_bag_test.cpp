// A bag written by Debian's python3-rosbag (tests/ingest/write_python_bag.py, run with
// /usr/bin/python3) reads back identically: the reader does not depend on our own writer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "ingest/rosbag_source.hpp"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

TEST(PythonBag, ReadsBackIdentically) {
  if (std::system("/usr/bin/python3 -c 'import rosbag, genpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag/genpy (python3-rosbag not installed)";
  }
  const std::string path = (test::fresh_dir("python_bag") / "python.bag").string();
  const std::string command = std::string("/usr/bin/python3 -B ") + LIVGO_SOURCE_DIR +
                              "/tests/ingest/write_python_bag.py " + path;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  RosbagSource source(path, test::options_for(RigTopics{}));
  const auto messages = test::read_all(source);
  EXPECT_EQ(source.summary().total_dropped(), 0u);
  ASSERT_EQ(messages.size(), 3u);
  const Time stamp = Time::from_utc_ns(1719217200LL * Time::kNsPerSecond + 250000000);

  const auto scans = test::all_of<LidarScan>(messages);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].start, stamp);
  ASSERT_EQ(scans[0].points.size(), 3u);
  const float xs[] = {1.5f, -2.25f, 3.0f};
  const std::uint32_t offsets[] = {0, 1000, 99999999};
  const std::uint8_t lines[] = {0, 1, 5};
  for (int i = 0; i < 3; ++i) {
    const LidarPoint& p = scans[0].points[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.x, xs[i]);
    EXPECT_EQ(p.y, 0.5f);
    EXPECT_EQ(p.z, -0.125f);
    EXPECT_EQ(p.intensity, 10.0f * (i + 1));
    // core keeps point times as float seconds: the nearest float to the message's ns.
    EXPECT_EQ(p.time_offset, static_cast<float>(offsets[i] * 1e-9));
    EXPECT_EQ(p.ring, lines[i]);
    EXPECT_EQ(p.tag, i == 0 ? 0x10 : 0);
  }

  const auto epochs = test::all_of<GnssEpoch>(messages);
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].t, Time::from_week_tow(2320, 116418.25));
  ASSERT_EQ(epochs[0].observations.size(), 1u);
  const GnssObservation& o = epochs[0].observations[0];
  EXPECT_EQ(o.sat, (SatelliteId{GnssSystem::gps, 5}));
  EXPECT_EQ(o.code_string(), "1C");
  EXPECT_EQ(o.frequency_hz, 1575.42e6);
  EXPECT_EQ(o.pseudorange_m, 21234567.125);
  EXPECT_EQ(o.carrier_phase_cycles, 111589123.5);
  EXPECT_EQ(o.doppler_hz, -1234.5);
  EXPECT_EQ(o.cn0_dbhz, 45.0);
  EXPECT_EQ(o.pseudorange_std_m, 0.32);
  EXPECT_EQ(o.carrier_phase_std_cycles, 0.004);
  EXPECT_EQ(o.doppler_std_hz, 0.016);
  EXPECT_EQ(o.lli, kLliSlip);

  const auto ionos = test::all_of<IonoParameters>(messages);
  ASSERT_EQ(ionos.size(), 1u);
  EXPECT_EQ(ionos[0].t, stamp);
  EXPECT_EQ(ionos[0].klobuchar.alpha[2], -5.9e-8);
  EXPECT_EQ(ionos[0].klobuchar.beta[3], -3.9e5);
}

}  // namespace
}  // namespace livgo::ingest
