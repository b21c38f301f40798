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

// The sensor_msgs types through python3-sensor-msgs' generated classes: values, times, Velodyne
// point layout, padded image rows and a PNG decoded by OpenCV (in RGB order on the wire, BGR in
// the decoded image).
TEST(PythonBag, SensorMsgsReadBackIdentically) {
  if (std::system("/usr/bin/python3 -c 'import rosbag, genpy, sensor_msgs.msg' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import sensor_msgs (python3-sensor-msgs not installed)";
  }
  const std::string path = (test::fresh_dir("python_sensor_bag") / "sensor.bag").string();
  const std::string command = std::string("/usr/bin/python3 -B ") + LIVGO_SOURCE_DIR +
                              "/tests/ingest/write_python_sensor_bag.py " + path;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  // Bag stamps are UTC; bag_to_gps_s = 18 makes them GPS time, as from_utc_ns does.
  const Time stamp = Time::from_utc_ns(1719217200LL * Time::kNsPerSecond + 250000000);
  for (const char* camera : {"/camera/image_raw/compressed", "/camera/image_raw"}) {
    RigTopics topics;
    topics.imu = "/imu";
    topics.lidar = "/velodyne_points";
    topics.lidar_type = LidarMessageType::pointcloud2;
    topics.camera = camera;
    auto options = test::options_for(topics);
    options.accel_unit = AccelUnit::mps2;
    RosbagSource source(path, options);
    const auto messages = test::read_all(source);
    EXPECT_EQ(source.summary().total_dropped(), 0u) << camera;

    const auto imu = test::all_of<ImuSample>(messages);
    ASSERT_EQ(imu.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(imu[k].t, stamp.add_seconds(0.005 * k));
      EXPECT_EQ(imu[k].gyro.x(), 0.01 * (k + 1));
      EXPECT_EQ(imu[k].gyro.z(), -0.03);
      EXPECT_EQ(imu[k].accel.y(), -0.2);
      EXPECT_EQ(imu[k].accel.z(), 9.81);
    }
    const auto scans = test::all_of<LidarScan>(messages);
    ASSERT_EQ(scans.size(), 1u);
    EXPECT_EQ(scans[0].start, stamp);
    ASSERT_EQ(scans[0].points.size(), 3u);
    const float xs[] = {1.5f, -2.25f, 3.0f}, times[] = {0.0f, 0.05f, 0.0999f};
    const std::uint16_t rings[] = {0, 1, 15};
    for (int i = 0; i < 3; ++i) {
      const LidarPoint& p = scans[0].points[static_cast<std::size_t>(i)];
      EXPECT_EQ(p.x, xs[i]);
      EXPECT_EQ(p.z, -0.125f);
      EXPECT_EQ(p.intensity, 10.0f * (i + 1));
      EXPECT_EQ(p.ring, rings[i]);
      EXPECT_EQ(p.time_offset, times[i]);
    }
    const auto images = test::all_of<Image>(messages);
    ASSERT_EQ(images.size(), 1u) << camera;
    const Image& im = images[0];
    if (std::string(camera) == "/camera/image_raw") {
      EXPECT_EQ(im.t, stamp.add_seconds(0.01));
      ASSERT_EQ(im.width, 2);
      ASSERT_EQ(im.height, 2);
      EXPECT_EQ(im.encoding, PixelEncoding::rgb8);
      EXPECT_EQ(im.pixels, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));  // padding dropped
    } else {
      EXPECT_EQ(im.t, stamp.add_seconds(0.02));
      ASSERT_EQ(im.width, 3);
      ASSERT_EQ(im.height, 2);
      EXPECT_EQ(im.encoding, PixelEncoding::bgr8);
      EXPECT_EQ(im.pixels, (std::vector<std::uint8_t>{0, 0, 255, 0, 255, 0, 255, 0, 0, 30, 20, 10, 30, 20, 10, 30, 20, 10}));
    }
  }
}

}  // namespace
}  // namespace livgo::ingest
