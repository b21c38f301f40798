// Bags written by the BagWriter read back through RosbagSource: every message type, exactly.
#include "ingest/rosbag_source.hpp"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/config.hpp"
#include "core/rtklib/navigation.hpp"
#include "ingest/ros_conversions.hpp"
#include "rosmsg/bag_writer.hpp"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

using test::all_of;
using test::fresh_dir;
using test::options_for;
using test::read_all;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Equal including NaN == NaN.
void expect_same(double expected, double actual, const char* what) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what;
  } else {
    EXPECT_EQ(expected, actual) << what;
  }
}

struct Sample {
  Time t0 = Time::from_utc_calendar(2024, 6, 24, 8, 20, 0.25);
  std::int64_t stamp = rosmsg::ros_stamp_from_utc(t0);
  ImuSample imu;
  LidarScan scan;
  GnssEpoch epoch;
  rtk::KeplerEphemeris gps, gal, bds;
  rtk::GlonassEphemeris glo;
  rtk::KlobucharParameters iono;

  Sample() {
    imu.t = t0;
    imu.gyro = {0.01, -0.02, 0.03};
    imu.accel = {0.1, -0.2, 9.81};
    scan.start = t0;
    for (int i = 0; i < 50; ++i) {
      LidarPoint p;
      p.x = 1.5f + 0.25f * i;
      p.y = -2.25f * i;
      p.z = 0.125f - 0.01f * i;
      p.intensity = static_cast<float>((i * 37) % 256);  // Livox reflectivity: integers
      p.time_offset = static_cast<float>(i * 0.0019876543);
      p.ring = static_cast<std::uint16_t>(i % 6);
      p.tag = static_cast<std::uint8_t>(i % 4 == 0 ? 0x10 : 0);
      scan.points.push_back(p);
    }
    epoch.t = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 18.25);
    GnssObservation g1;
    g1.sat = {GnssSystem::gps, 5};
    g1.code = {{'1', 'C'}};
    g1.frequency_hz = 1575.42e6;
    g1.pseudorange_m = 21234567.125;
    g1.carrier_phase_cycles = 111589123.5;
    g1.doppler_hz = -1234.5;
    g1.cn0_dbhz = 45;
    g1.lli = kLliSlip;
    g1.pseudorange_std_m = 0.32;
    g1.carrier_phase_std_cycles = 0.004;
    g1.doppler_std_hz = 0.016;
    GnssObservation g2 = g1;  // second signal, no phase, half-cycle unresolved
    g2.code = {{'2', 'L'}};
    g2.frequency_hz = 1227.60e6;
    g2.carrier_phase_cycles = kNaN;
    g2.lli = 0;
    g2.pseudorange_std_m = kNaN;
    GnssObservation r = g1;
    r.sat = {GnssSystem::glonass, 7};
    r.frequency_hz = 1602e6 - 4 * 0.5625e6;
    r.lli = kLliHalfCycle;
    GnssObservation e = g1;
    e.sat = {GnssSystem::galileo, 11};
    e.code = {{'7', 'Q'}};
    e.frequency_hz = 1207.14e6;
    e.lli = 0;
    e.cn0_dbhz = kNaN;
    GnssObservation c = g1;
    c.sat = {GnssSystem::beidou, 20};
    c.code = {{'2', 'I'}};
    c.frequency_hz = 1561.098e6;
    c.lli = 0;
    c.pseudorange_m = kNaN;
    epoch.observations = {g1, g2, r, e, c};

    gps.sat = {GnssSystem::gps, 5};
    gps.toe = Time::from_week_tow(2320, 122400.0);
    gps.toc = gps.toe;
    gps.ttr = gps.toe.add_ns(-3600 * Time::kNsPerSecond);
    gps.iode = 45, gps.iodc = 301, gps.health = 0, gps.code = 1, gps.ura = 0;
    gps.A = 26559700.0, gps.e = 0.0123, gps.i0 = 0.96, gps.omg = 0.5, gps.OMG0 = -2.1;
    gps.M0 = 1.2, gps.delta_n = 4.5e-9, gps.OMG_dot = -8.1e-9, gps.i_dot = 1.0e-10;
    gps.cuc = 1e-6, gps.cus = 2e-6, gps.crc = 250.0, gps.crs = -30.0, gps.cic = 3e-8;
    gps.cis = -4e-8, gps.af0 = 1.5e-4, gps.af1 = -2e-12, gps.af2 = 0.0, gps.tgd0 = -1.1e-8;
    const WeekTow wt = rtk::ephemeris_week_tow(GnssSystem::gps, gps.toe);
    gps.week = wt.week, gps.toe_tow = wt.tow;
    gal = gps;
    gal.sat = {GnssSystem::galileo, 11};
    gal.ura = 107;  // SISA index
    gal.code = 517;
    bds = gps;
    bds.sat = {GnssSystem::beidou, 20};
    bds.ura = 2;
    bds.tgd1 = 2.2e-9;
    const WeekTow bt = rtk::ephemeris_week_tow(GnssSystem::beidou, bds.toe);
    bds.week = bt.week, bds.toe_tow = bt.tow;

    glo.sat = {GnssSystem::glonass, 7};
    glo.toe = Time::from_week_tow(2320, 123300.0);
    glo.tof = glo.toe.add_ns(-900 * Time::kNsPerSecond);
    glo.frequency_channel = -4;
    glo.iode = 37, glo.health = 0, glo.age = 2, glo.ura = 2;
    glo.position = {12345678.0, -9876543.0, 19283746.0};
    glo.velocity = {1234.5, -2345.6, 345.7};
    glo.acceleration = {1e-6, -2e-6, 3e-6};
    glo.tau_n = -3.5e-5, glo.gamma = 9.1e-13, glo.delta_tau_n = 2.8e-9;

    iono.alpha[0] = 1.1e-8, iono.alpha[1] = 2.2e-8, iono.alpha[2] = -5.9e-8;
    iono.alpha[3] = -1.2e-7, iono.beta[0] = 1.0e5, iono.beta[1] = 1.2e5;
    iono.beta[2] = -6.5e4, iono.beta[3] = -3.9e5;
  }
};

void expect_same_scan(const LidarScan& expected, const LidarScan& actual) {
  EXPECT_EQ(expected.start, actual.start);
  ASSERT_EQ(expected.points.size(), actual.points.size());
  for (std::size_t i = 0; i < expected.points.size(); ++i) {
    const LidarPoint& e = expected.points[i];
    const LidarPoint& a = actual.points[i];
    EXPECT_EQ(e.x, a.x);
    EXPECT_EQ(e.y, a.y);
    EXPECT_EQ(e.z, a.z);
    EXPECT_EQ(e.intensity, a.intensity);
    // Livox carries whole ns: the times agree to the ns the message can hold.
    EXPECT_EQ(std::llround(e.time_offset * 1e9), std::llround(a.time_offset * 1e9)) << i;
    EXPECT_NEAR(e.time_offset, a.time_offset, 0.5e-9 + 1e-7 * e.time_offset) << i;
    EXPECT_EQ(e.ring, a.ring);
  }
}

void expect_same_kepler(const rtk::KeplerEphemeris& e, const rtk::KeplerEphemeris& a) {
  EXPECT_EQ(e.sat, a.sat);
  EXPECT_EQ(e.toe, a.toe);
  EXPECT_EQ(e.toc, a.toc);
  EXPECT_EQ(e.ttr, a.ttr);
  EXPECT_EQ(e.week, a.week);
  EXPECT_EQ(e.toe_tow, a.toe_tow);
  EXPECT_EQ(e.iode, a.iode);
  EXPECT_EQ(e.iodc, a.iodc);
  EXPECT_EQ(e.health, a.health);
  EXPECT_EQ(e.code, a.code);
  EXPECT_EQ(e.ura, a.ura);
  const double ev[] = {e.A,       e.e,     e.i0,  e.omg, e.OMG0, e.M0,  e.delta_n,
                       e.OMG_dot, e.i_dot, e.cuc, e.cus, e.crc,  e.crs, e.cic,
                       e.cis,     e.af0,   e.af1, e.af2, e.tgd0, e.tgd1};
  const double av[] = {a.A,       a.e,     a.i0,  a.omg, a.OMG0, a.M0,  a.delta_n,
                       a.OMG_dot, a.i_dot, a.cuc, a.cus, a.crc,  a.crs, a.cic,
                       a.cis,     a.af0,   a.af1, a.af2, a.tgd0, a.tgd1};
  for (int i = 0; i < 20; ++i) EXPECT_EQ(ev[i], av[i]) << "field " << i;
}

TEST(RosbagSource, EveryMessageTypeRoundTripsExactly) {
  const Sample s;
  const auto path = (fresh_dir("roundtrip") / "all.bag").string();
  {
    rosmsg::BagWriter w(path, rosmsg::BagCompression::lz4);
    const RigTopics topics;
    w.write_imu(topics.imu, s.imu, s.stamp);
    w.write_livox(topics.lidar, s.scan, s.stamp);
    w.write_gnss_meas(topics.gnss_meas, s.epoch);
    w.write_ephemeris(topics.gnss_ephem, s.gps);
    w.write_ephemeris(topics.gnss_ephem, s.gal);
    w.write_ephemeris(topics.gnss_ephem, s.bds);
    w.write_glonass_ephemeris(topics.gnss_glo_ephem, s.glo);
    w.write_iono(topics.gnss_iono, s.iono, s.stamp + 7);
    w.write_navsatfix(topics.gnss_fix, 31.02, 121.43, 12.5, s.stamp + 9, 2, 1);
    w.write_imu("/not/configured", s.imu, s.stamp);
    w.close();
  }
  RosbagSource source(path, options_for(RigTopics{}));
  const auto messages = read_all(source);
  ASSERT_EQ(messages.size(), 9u);
  EXPECT_TRUE(source.summary().errors.empty());

  const auto imus = all_of<ImuSample>(messages);
  ASSERT_EQ(imus.size(), 1u);
  EXPECT_EQ(imus[0].t, s.t0);
  EXPECT_EQ(imus[0].gyro, s.imu.gyro);
  EXPECT_EQ(imus[0].accel, s.imu.accel);
  EXPECT_EQ(source.accel_unit(), AccelUnit::mps2);

  const auto scans = all_of<LidarScan>(messages);
  ASSERT_EQ(scans.size(), 1u);
  expect_same_scan(s.scan, scans[0]);
  for (std::size_t i = 0; i < s.scan.points.size(); ++i)
    EXPECT_EQ(s.scan.points[i].tag, scans[0].points[i].tag);

  const auto epochs = all_of<GnssEpoch>(messages);
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].t, s.epoch.t);
  ASSERT_EQ(epochs[0].observations.size(), s.epoch.observations.size());
  for (std::size_t i = 0; i < s.epoch.observations.size(); ++i) {
    const auto& e = s.epoch.observations[i];
    const auto& a = epochs[0].observations[i];
    EXPECT_EQ(e.sat, a.sat);
    EXPECT_EQ(e.code, a.code);
    EXPECT_EQ(e.frequency_hz, a.frequency_hz);
    expect_same(e.pseudorange_m, a.pseudorange_m, "psr");
    expect_same(e.carrier_phase_cycles, a.carrier_phase_cycles, "cp");
    expect_same(e.doppler_hz, a.doppler_hz, "doppler");
    expect_same(e.cn0_dbhz, a.cn0_dbhz, "cn0");
    expect_same(e.pseudorange_std_m, a.pseudorange_std_m, "psr std");
    expect_same(e.carrier_phase_std_cycles, a.carrier_phase_std_cycles, "cp std");
    expect_same(e.doppler_std_hz, a.doppler_std_hz, "doppler std");
    EXPECT_EQ(e.lli, a.lli) << i;
  }

  const auto keplers = all_of<rtk::KeplerEphemeris>(messages);
  ASSERT_EQ(keplers.size(), 3u);
  expect_same_kepler(s.gps, keplers[0]);
  expect_same_kepler(s.gal, keplers[1]);
  expect_same_kepler(s.bds, keplers[2]);

  const auto glos = all_of<rtk::GlonassEphemeris>(messages);
  ASSERT_EQ(glos.size(), 1u);
  EXPECT_EQ(glos[0].sat, s.glo.sat);
  EXPECT_EQ(glos[0].toe, s.glo.toe);
  EXPECT_EQ(glos[0].tof, s.glo.tof);
  EXPECT_EQ(glos[0].frequency_channel, s.glo.frequency_channel);
  EXPECT_EQ(glos[0].iode, s.glo.iode);
  EXPECT_EQ(glos[0].age, s.glo.age);
  EXPECT_EQ(glos[0].ura, s.glo.ura);
  EXPECT_EQ(glos[0].position, s.glo.position);
  EXPECT_EQ(glos[0].velocity, s.glo.velocity);
  EXPECT_EQ(glos[0].acceleration, s.glo.acceleration);
  EXPECT_EQ(glos[0].tau_n, s.glo.tau_n);
  EXPECT_EQ(glos[0].gamma, s.glo.gamma);
  EXPECT_EQ(glos[0].delta_tau_n, s.glo.delta_tau_n);

  const auto ionos = all_of<IonoParameters>(messages);
  ASSERT_EQ(ionos.size(), 1u);
  EXPECT_EQ(ionos[0].t, s.t0.add_ns(7));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(ionos[0].klobuchar.alpha[i], s.iono.alpha[i]);
    EXPECT_EQ(ionos[0].klobuchar.beta[i], s.iono.beta[i]);
  }
  const auto fixes = all_of<NavSatFix>(messages);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(fixes[0].t, s.t0.add_ns(9));
  EXPECT_EQ(fixes[0].latitude_deg, 31.02);
  EXPECT_EQ(fixes[0].longitude_deg, 121.43);
  EXPECT_EQ(fixes[0].height_m, 12.5);
  EXPECT_EQ(fixes[0].status, 2);
  EXPECT_EQ(fixes[0].service, 1);

  // The summary counts what was read, per topic, and only configured topics.
  const SourceSummary& sum = source.summary();
  EXPECT_EQ(sum.format, "rosbag1");
  EXPECT_EQ(sum.total_read(), 9u);
  EXPECT_EQ(sum.total_delivered(), 9u);
  EXPECT_EQ(sum.total_dropped(), 0u);
  EXPECT_EQ(sum.topics.count("/not/configured"), 0u);
  EXPECT_EQ(sum.topics.at("/ublox_driver/ephem").read, 3u);
}

TEST(RosbagSource, BagToGpsOffsetIsApplied) {
  const Sample s;
  const auto path = (fresh_dir("offset") / "imu.bag").string();
  {
    rosmsg::BagWriter w(path);
    w.write_imu("/imu", s.imu, s.stamp);
  }
  RigTopics topics;
  topics.imu = "/imu";
  RosbagSource source(path, options_for(topics, 18.25));
  const auto messages = read_all(source);
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0].t, s.t0.add_ns(250'000'000));
}

// ublox_driver stamps receiver_lla and iono_params with GPS time from the Unix epoch: with
// rig.time.gnss_header_clock = gps they take no bag_to_gps_s, everything else still does.
TEST(RosbagSource, GpsStampedFixAndIonoTakeNoOffset) {
  const Sample s;
  const auto path = (fresh_dir("gps_stamps") / "ublox.bag").string();
  const RigTopics topics;
  {
    rosmsg::BagWriter w(path);
    w.write_imu(topics.imu, s.imu, s.stamp);
    w.write_iono(topics.gnss_iono, s.iono, rosmsg::ros_stamp_from_gpst(s.t0));
    w.write_navsatfix(topics.gnss_fix, 31.02, 121.43, 12.5, rosmsg::ros_stamp_from_gpst(s.t0), 2,
                      1);
  }
  for (const GnssHeaderClock clock : {GnssHeaderClock::gps, GnssHeaderClock::recorder}) {
    RosbagSourceOptions options = options_for(topics);
    options.time.gnss_header_clock = clock;
    RosbagSource source(path, options);
    const auto messages = read_all(source);
    const auto imus = all_of<ImuSample>(messages);
    const auto ionos = all_of<IonoParameters>(messages);
    const auto fixes = all_of<NavSatFix>(messages);
    ASSERT_EQ(imus.size(), 1u);
    ASSERT_EQ(ionos.size(), 1u);
    ASSERT_EQ(fixes.size(), 1u);
    EXPECT_EQ(imus[0].t, s.t0);
    // Read as a recorder stamp, a GPS stamp lands bag_to_gps_s (18 s) late.
    const Time expected = clock == GnssHeaderClock::gps ? s.t0 : s.t0.add_seconds(18.0);
    EXPECT_EQ(ionos[0].t, expected);
    EXPECT_EQ(fixes[0].t, expected);
  }
}

TEST(RosbagSource, LivoxDriver2AndPointCloud2RoundTrip) {
  const Sample s;
  const auto path = (fresh_dir("lidar") / "lidar.bag").string();
  {
    rosmsg::BagWriter w(path);
    w.write_livox("/livox/mid360/lidar", s.scan, s.stamp, true);
    w.write_pointcloud2("/velodyne_points", s.scan, s.stamp + 100'000'000);
  }
  RigTopics mid360;
  mid360.lidar = "/livox/mid360/lidar";
  mid360.lidar_type = LidarMessageType::livox2;
  RosbagSource livox2(path, options_for(mid360));
  const auto a = all_of<LidarScan>(read_all(livox2));
  ASSERT_EQ(a.size(), 1u);
  expect_same_scan(s.scan, a[0]);

  RigTopics velodyne;
  velodyne.lidar = "/velodyne_points";
  velodyne.lidar_type = LidarMessageType::pointcloud2;
  RosbagSource pc2(path, options_for(velodyne));
  const auto b = all_of<LidarScan>(read_all(pc2));
  ASSERT_EQ(b.size(), 1u);
  LidarScan expected = s.scan;
  expected.start = s.t0.add_ns(100'000'000);
  expect_same_scan(expected, b[0]);
  for (std::size_t i = 0; i < expected.points.size(); ++i)  // float seconds: bit for bit
    EXPECT_EQ(expected.points[i].time_offset, b[0].points[i].time_offset);
}

TEST(RosbagSource, AccelerationInGIsDetectedAndConverted) {
  const Sample s;
  const auto path = (fresh_dir("accel_g") / "imu.bag").string();
  {
    rosmsg::BagWriter w(path);
    for (int i = 0; i < 300; ++i) {
      ImuSample imu = s.imu;
      imu.t = s.t0.add_ns(i * 5'000'000);
      w.write_imu("/livox/avia/imu", imu, s.stamp + i * 5'000'000, "imu", 1.0 / 9.80665);
    }
  }
  RosbagSource detected(path, options_for(RigTopics{}));
  EXPECT_EQ(detected.accel_unit(), AccelUnit::g);
  const auto imus = all_of<ImuSample>(read_all(detected));
  ASSERT_EQ(imus.size(), 300u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(imus[0].accel[k], s.imu.accel[k], 1e-12);

  RosbagSourceOptions forced = options_for(RigTopics{});
  forced.accel_unit = AccelUnit::mps2;  // the configuration wins over detection
  RosbagSource configured(path, forced);
  EXPECT_EQ(configured.accel_unit(), AccelUnit::mps2);
  const auto raw = all_of<ImuSample>(read_all(configured));
  EXPECT_NEAR(raw[0].accel.z(), 9.81 / 9.80665, 1e-12);
}

TEST(RosbagSource, CompressedAndRawImagesDecode) {
  const Sample s;
  cv::Mat color(48, 64, CV_8UC3);
  cv::Mat gray(48, 64, CV_8UC1);
  for (int r = 0; r < color.rows; ++r) {
    for (int c = 0; c < color.cols; ++c) {
      color.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(r * 5), static_cast<uchar>(c * 4),
                                            static_cast<uchar>((r + c) % 256));
      gray.at<uchar>(r, c) = static_cast<uchar>(r * c % 256);
    }
  }
  std::vector<std::uint8_t> png, jpeg, gray_png;
  ASSERT_TRUE(cv::imencode(".png", color, png));
  ASSERT_TRUE(cv::imencode(".jpg", color, jpeg));
  ASSERT_TRUE(cv::imencode(".png", gray, gray_png));
  const auto path = (fresh_dir("images") / "images.bag").string();
  {
    rosmsg::BagWriter w(path);
    w.write_compressed_image("/cam", png, s.stamp, "png");
    w.write_compressed_image("/cam", jpeg, s.stamp + 1, "jpeg");
    w.write_compressed_image("/cam", gray_png, s.stamp + 2, "png");
  }
  {
    // sensor_msgs/Image has no BagWriter method: written directly, with padded rows.
    rosbag::Bag bag(path, rosbag::bagmode::Append);
    for (const std::string encoding : {"rgb8", "bgr8", "mono8"}) {
      sensor_msgs::Image msg;
      msg.header.stamp = ros::Time(static_cast<std::uint32_t>(s.stamp / 1000000000),
                                   static_cast<std::uint32_t>(s.stamp % 1000000000));
      msg.header.stamp += ros::Duration(0, 10);
      msg.width = 5;
      msg.height = 3;
      msg.encoding = encoding;
      const int bpp = encoding == "mono8" ? 1 : 3;
      msg.step = 5 * bpp + 3;
      msg.data.resize(msg.step * 3);
      for (std::size_t i = 0; i < msg.data.size(); ++i) msg.data[i] = static_cast<std::uint8_t>(i);
      bag.write("/raw", msg.header.stamp, msg);
    }
  }
  RigTopics topics;
  topics.camera = "/cam";
  RosbagSource compressed(path, options_for(topics));
  const auto images = all_of<Image>(read_all(compressed));
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[0].t, s.t0);
  EXPECT_EQ(images[0].encoding, PixelEncoding::bgr8);
  ASSERT_TRUE(images[0].valid());
  EXPECT_EQ(images[0].width, 64);
  EXPECT_EQ(std::vector<std::uint8_t>(color.data, color.data + color.total() * 3),
            images[0].pixels);  // PNG is lossless
  EXPECT_EQ(images[1].height, 48);
  EXPECT_TRUE(images[1].valid());
  EXPECT_EQ(images[2].encoding, PixelEncoding::mono8);
  EXPECT_EQ(std::vector<std::uint8_t>(gray.data, gray.data + gray.total()), images[2].pixels);

  topics.camera = "/raw";
  RosbagSource raw(path, options_for(topics));
  const auto raws = all_of<Image>(read_all(raw));
  ASSERT_EQ(raws.size(), 3u);
  EXPECT_EQ(raws[0].encoding, PixelEncoding::rgb8);
  EXPECT_EQ(raws[1].encoding, PixelEncoding::bgr8);
  EXPECT_EQ(raws[2].encoding, PixelEncoding::mono8);
  for (const auto& image : raws) {
    ASSERT_TRUE(image.valid());
    const int bpp = bytes_per_pixel(image.encoding);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 5 * bpp; ++c) {
        EXPECT_EQ(image.pixels[static_cast<std::size_t>(r * 5 * bpp + c)],
                  (r * (5 * bpp + 3) + c) % 256);
      }
    }
  }
}

// PointCloud2 time fields of the common drivers, built directly.
sensor_msgs::PointCloud2 cloud_with_time(const std::string& name, std::uint8_t datatype,
                                         const std::vector<double>& times) {
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = ros::Time(1719217200, 500000000);
  const std::uint32_t size = datatype == sensor_msgs::PointField::FLOAT64 ? 8 : 4;
  auto field = [](const std::string& n, std::uint32_t offset, std::uint8_t type) {
    sensor_msgs::PointField f;
    f.name = n;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    return f;
  };
  msg.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32),
                field("y", 4, sensor_msgs::PointField::FLOAT32),
                field("z", 8, sensor_msgs::PointField::FLOAT32),
                field("intensity", 12, sensor_msgs::PointField::FLOAT32),
                field(name, 16, datatype),
                field("ring", 16 + size, sensor_msgs::PointField::UINT8)};
  msg.point_step = 16 + size + 1;
  msg.height = 1;
  msg.width = static_cast<std::uint32_t>(times.size());
  msg.row_step = msg.point_step * msg.width;
  msg.data.assign(msg.row_step, 0);
  for (std::size_t i = 0; i < times.size(); ++i) {
    std::uint8_t* p = msg.data.data() + i * msg.point_step;
    const float xyz[4] = {1.0f + i, 2.0f, 3.0f, 7.0f};
    std::memcpy(p, xyz, 16);
    if (datatype == sensor_msgs::PointField::FLOAT64) {
      std::memcpy(p + 16, &times[i], 8);
    } else if (datatype == sensor_msgs::PointField::FLOAT32) {
      const float f = static_cast<float>(times[i]);
      std::memcpy(p + 16, &f, 4);
    } else {
      const std::uint32_t u = static_cast<std::uint32_t>(times[i]);
      std::memcpy(p + 16, &u, 4);
    }
    p[16 + size] = static_cast<std::uint8_t>(i);
  }
  return msg;
}

TEST(RosConversions, PointCloud2TimeFieldsOfCommonDrivers) {
  const Time stamp = gps_from_bag_stamp(ros::Time(1719217200, 500000000), 18.0);
  ConversionNotes notes;
  // Ouster: t, uint32 ns after the stamp.
  auto ouster = lidar_from_pointcloud2(
      cloud_with_time("t", sensor_msgs::PointField::UINT32, {0, 50'000'000, 99'000'000}), 18.0,
      notes);
  ASSERT_TRUE(ouster);
  EXPECT_EQ(ouster->start, stamp);
  EXPECT_FLOAT_EQ(ouster->points[1].time_offset, 0.05f);
  EXPECT_FLOAT_EQ(ouster->points[2].time_offset, 0.099f);
  EXPECT_EQ(ouster->points[2].ring, 2);
  // Livox PointCloud2: offset_time, uint32 ns.
  auto livox = lidar_from_pointcloud2(
      cloud_with_time("offset_time", sensor_msgs::PointField::UINT32, {0, 1000}), 18.0, notes);
  ASSERT_TRUE(livox);
  EXPECT_FLOAT_EQ(livox->points[1].time_offset, 1e-6f);
  // Hesai: timestamp, float64 absolute seconds in the recorder's clock.
  auto hesai =
      lidar_from_pointcloud2(cloud_with_time("timestamp", sensor_msgs::PointField::FLOAT64,
                                             {1719217200.5, 1719217200.525, 1719217200.55}),
                             18.0, notes);
  ASSERT_TRUE(hesai);
  EXPECT_EQ(hesai->start, stamp);
  EXPECT_NEAR(hesai->points[1].time_offset, 0.025, 1e-6);
  EXPECT_NEAR(hesai->points[2].time_offset, 0.05, 1e-6);
  // Livox driver 2 PointCloud2: timestamp, float64 absolute ns.
  auto livox2 =
      lidar_from_pointcloud2(cloud_with_time("timestamp", sensor_msgs::PointField::FLOAT64,
                                             {1719217200.5e9, 1719217200.5e9 + 2e6}),
                             18.0, notes);
  ASSERT_TRUE(livox2);
  EXPECT_NEAR(livox2->points[1].time_offset, 0.002, 1e-6);
  // Velodyne stamped at the scan end: negative times move the start back.
  auto velodyne = lidar_from_pointcloud2(
      cloud_with_time("time", sensor_msgs::PointField::FLOAT32, {-0.1, -0.05, 0.0}), 18.0, notes);
  ASSERT_TRUE(velodyne);
  EXPECT_NEAR(diff_seconds(velodyne->start, stamp), -0.1, 1e-8);
  EXPECT_NEAR(velodyne->points[0].time_offset, 0.0, 1e-8);
  EXPECT_NEAR(velodyne->points[2].time_offset, 0.1, 1e-7);
  EXPECT_TRUE(notes.removed.empty());
  EXPECT_TRUE(notes.rejected.empty());
  // No time field: offsets 0, counted.
  auto none = lidar_from_pointcloud2(
      cloud_with_time("other", sensor_msgs::PointField::UINT32, {5, 6}), 18.0, notes);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->points[1].time_offset, 0.f);
  EXPECT_EQ(notes.removed["no per-point time"], 2u);
}

TEST(Presets, M3dgrRigsLoadWithTheirTopics) {
  const Config avia = Config::load_file(std::string(LIVGO_SOURCE_DIR) + "/config/m3dgr_avia.yaml");
  const RigOptions a = avia.get<RigOptions>("rig");  // the estimator sections: pipeline tests
  EXPECT_EQ(a.topics.lidar, "/livox/avia/lidar");
  EXPECT_EQ(a.topics.imu, "/livox/avia/imu");
  EXPECT_EQ(a.topics.camera, "/camera/color/image_raw/compressed");
  EXPECT_EQ(a.topics.gnss_meas, "/ublox_driver/range_meas");
  EXPECT_EQ(a.time.bag_to_gps_s, 18.0);
  EXPECT_EQ(a.time.gnss_header_clock, GnssHeaderClock::gps);  // ublox_driver
  EXPECT_EQ(a.lidar.imu_T_lidar(0, 3), 0.04165);
  const Eigen::Matrix3d rotation = a.camera.imu_T_camera.topLeftCorner<3, 3>();
  EXPECT_NEAR(rotation.determinant(), 1.0, 1e-5);
  const Config mid = Config::load_file(std::string(LIVGO_SOURCE_DIR) + "/config/m3dgr_mid360.yaml");
  const RigOptions m = mid.get<RigOptions>("rig");
  EXPECT_EQ(m.topics.lidar, "/livox/mid360/lidar");
  EXPECT_EQ(m.topics.imu, "/livox/mid360/imu");
  EXPECT_EQ(m.lidar.imu_T_lidar(2, 3), 0.04412);
}

TEST(RosConversions, AccelUnitDetection) {
  EXPECT_EQ(detect_accel_unit({{0.01, 0.02, 0.99}, {0.0, 0.0, 1.01}}), AccelUnit::g);
  EXPECT_EQ(detect_accel_unit({{0.1, 0.2, 9.79}}), AccelUnit::mps2);
  EXPECT_EQ(detect_accel_unit({{0.0, 0.0, 4.0}}), std::nullopt);
  EXPECT_EQ(detect_accel_unit({}), std::nullopt);
}

}  // namespace
}  // namespace livgo::ingest
