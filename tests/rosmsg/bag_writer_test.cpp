#include "rosmsg/bag_writer.hpp"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "rosmsg/gnss_comm/GnssEphemMsg.h"
#include "rosmsg/gnss_comm/GnssGloEphemMsg.h"
#include "rosmsg/gnss_comm/GnssMeasMsg.h"
#include "rosmsg/gnss_comm/StampedFloat64Array.h"
#include "rosmsg/livox_ros_driver/CustomMsg.h"
#include "rosmsg/livox_ros_driver2/CustomMsg.h"

namespace livgo::rosmsg {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("livgo_rosmsg_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// md5sums as published for the original types (bags, other workspaces' gencpp output) and as
// Debian's sensor_msgs headers declare them.
const std::map<std::string, std::string> kMd5 = {
    {"sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2"},
    {"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181"},
    {"sensor_msgs/CompressedImage", "8f7a12909da2c9d3332d540a0977563f"},
    {"sensor_msgs/NavSatFix", "2d3a8cd499b9b4a0249fb98fd05cfa48"},
    {"livox_ros_driver/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"},
    {"livox_ros_driver2/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"},
    {"gnss_comm/GnssMeasMsg", "0eafeb530a3e6637722c4e296734c119"},
    {"gnss_comm/GnssEphemMsg", "b4346f99e431c870e392a438684c0fe8"},
    {"gnss_comm/GnssGloEphemMsg", "6893dee0d8b1c9325a6693f3488e0144"},
    {"gnss_comm/StampedFloat64Array", "fb60495edd59d3fcf90e173153ae8a9a"},
};

struct Expected {
  std::string type;
  int count;
};

// The M3DGR-like topic set the sample bag holds.
const std::map<std::string, Expected> kTopics = {
    {"/livox/imu", {"sensor_msgs/Imu", 2}},
    {"/livox/avia/lidar", {"livox_ros_driver/CustomMsg", 1}},
    {"/livox/mid360/lidar", {"livox_ros_driver2/CustomMsg", 1}},
    {"/velodyne_points", {"sensor_msgs/PointCloud2", 1}},
    {"/camera/color/image_raw/compressed", {"sensor_msgs/CompressedImage", 1}},
    {"/ublox_driver/range_meas", {"gnss_comm/GnssMeasMsg", 1}},
    {"/ublox_driver/ephem", {"gnss_comm/GnssEphemMsg", 2}},
    {"/ublox_driver/glo_ephem", {"gnss_comm/GnssGloEphemMsg", 1}},
    {"/ublox_driver/iono_params", {"gnss_comm/StampedFloat64Array", 1}},
    {"/ublox_driver/receiver_lla", {"sensor_msgs/NavSatFix", 1}},
};

// Everything the sample bag is made of.
struct Sample {
  Time t0 = Time::from_utc_calendar(2024, 6, 24, 8, 20, 0.25);
  std::int64_t stamp = ros_stamp_from_utc(t0);
  ImuSample imu;
  LidarScan scan;
  std::vector<std::uint8_t> jpeg{0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10,
                                 'J',  'F',  'I',  'F',  0xFF, 0xD9};
  GnssEpoch epoch;
  rtk::KeplerEphemeris gps, bds;
  rtk::GlonassEphemeris glo;
  rtk::KlobucharParameters iono;

  Sample() {
    imu.t = t0;
    imu.gyro = {0.01, -0.02, 0.03};
    imu.accel = {0.1, -0.2, 9.81};
    scan.start = t0;
    LidarPoint a;
    a.x = 1.5f, a.y = -2.25f, a.z = 0.125f, a.intensity = 12.6f, a.time_offset = 0.f, a.ring = 3;
    a.tag = 0x10;
    LidarPoint b = a;
    b.x = 10.f, b.intensity = 300.f, b.time_offset = 0.0625f, b.ring = 15, b.tag = 0;
    LidarPoint c = a;
    c.z = -1.f, c.intensity = 0.f, c.time_offset = 0.09375f, c.ring = 0;
    scan.points = {a, b, c};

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
    GnssObservation g2 = g1;  // same satellite, second signal, no phase
    g2.code = {{'2', 'L'}};
    g2.frequency_hz = 1227.60e6;
    g2.pseudorange_m = 21234569.5;
    g2.carrier_phase_cycles = kNaN;
    g2.lli = kLliHalfCycle;
    g2.pseudorange_std_m = kNaN;
    GnssObservation r = g1;
    r.sat = {GnssSystem::glonass, 7};
    r.frequency_hz = 1602e6 - 4 * 0.5625e6;
    r.lli = 0;
    GnssObservation qzss = g1;  // gnss_comm has no QZSS numbers: skipped
    qzss.sat = {GnssSystem::qzss, 1};
    GnssObservation c20 = g1;
    c20.sat = {GnssSystem::beidou, 20};
    c20.code = {{'2', 'I'}};
    c20.frequency_hz = 1561.098e6;
    c20.lli = 0;
    epoch.observations = {g1, r, qzss, g2, c20};

    gps.sat = {GnssSystem::gps, 5};
    gps.toe = Time::from_week_tow(2320, 122400.0);
    gps.toc = gps.toe;
    gps.ttr = gps.toe.add_ns(-3600 * Time::kNsPerSecond);
    gps.week = 2320;
    gps.toe_tow = 122400.0;
    gps.iode = 45, gps.iodc = 301, gps.health = 0, gps.code = 1, gps.ura = 0;
    gps.A = 26559700.0, gps.e = 0.0123, gps.i0 = 0.96, gps.omg = 0.5, gps.OMG0 = -2.1;
    gps.M0 = 1.2, gps.delta_n = 4.5e-9, gps.OMG_dot = -8.1e-9, gps.i_dot = 1.0e-10;
    gps.cuc = 1e-6, gps.cus = 2e-6, gps.crc = 250.0, gps.crs = -30.0, gps.cic = 3e-8;
    gps.cis = -4e-8, gps.af0 = 1.5e-4, gps.af1 = -2e-12, gps.af2 = 0.0, gps.tgd0 = -1.1e-8;
    bds = gps;
    bds.sat = {GnssSystem::beidou, 20};
    bds.week = 964;  // BDT week, as RTKLIB keeps it; gnss_comm wants GPS week/tow of toe
    bds.toe_tow = 122400.0 - 14.0;
    bds.ura = 2;
    bds.tgd1 = 2.2e-9;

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

std::int64_t ros_ns(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

void write_sample(const std::string& path, const Sample& s, BagCompression compression) {
  BagWriter writer(path, compression);
  writer.write_imu("/livox/imu", s.imu, s.stamp, "livox_frame");
  writer.write_imu("/livox/imu", s.imu, s.stamp + 5'000'000, "livox_frame", 1.0 / 9.80665);
  writer.write_livox("/livox/avia/lidar", s.scan, s.stamp);
  writer.write_livox("/livox/mid360/lidar", s.scan, s.stamp, true);
  writer.write_pointcloud2("/velodyne_points", s.scan, s.stamp);
  writer.write_compressed_image("/camera/color/image_raw/compressed", s.jpeg, s.stamp + 1000);
  EXPECT_EQ(writer.write_gnss_meas("/ublox_driver/range_meas", s.epoch), 4u);
  EXPECT_TRUE(writer.write_ephemeris("/ublox_driver/ephem", s.gps));
  EXPECT_TRUE(writer.write_ephemeris("/ublox_driver/ephem", s.bds, s.stamp));
  EXPECT_TRUE(writer.write_glonass_ephemeris("/ublox_driver/glo_ephem", s.glo));
  writer.write_iono("/ublox_driver/iono_params", s.iono, ros_stamp_from_gpst(s.gps.ttr));
  writer.write_navsatfix("/ublox_driver/receiver_lla", 35.13469901, 136.97757549, 104.8626,
                         ros_stamp_from_gpst(s.epoch.t), 3, 0);
  EXPECT_EQ(writer.message_count(), 12u);
  writer.close();
}

TEST(BagWriter, TopicsTypesMd5sumsAndDefinitions) {
  const fs::path dir = fresh_dir("types");
  const std::string path = (dir / "sample.bag").string();
  write_sample(path, Sample(), BagCompression::none);

  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::map<std::string, int> counts;
  for (const rosbag::MessageInstance& m : view) {
    ++counts[m.getTopic()];
    ASSERT_TRUE(kTopics.count(m.getTopic())) << m.getTopic();
    EXPECT_EQ(m.getDataType(), kTopics.at(m.getTopic()).type);
    EXPECT_EQ(m.getMD5Sum(), kMd5.at(m.getDataType())) << m.getDataType();
  }
  for (const auto& [topic, expected] : kTopics) EXPECT_EQ(counts[topic], expected.count) << topic;

  // The stored definitions are the full texts, nested types included.
  std::map<std::string, std::string> definition;
  for (const rosbag::ConnectionInfo* c : view.getConnections())
    definition[c->datatype] = c->msg_def;
  EXPECT_EQ(definition["livox_ros_driver/CustomMsg"],
            ros::message_traits::definition<livox_ros_driver::CustomMsg>());
  EXPECT_NE(definition["livox_ros_driver/CustomMsg"].find("\nMSG: livox_ros_driver/CustomPoint\n"),
            std::string::npos);
  EXPECT_NE(definition["livox_ros_driver2/CustomMsg"].find("\nMSG: std_msgs/Header\n"),
            std::string::npos);
  EXPECT_NE(definition["gnss_comm/GnssMeasMsg"].find("\nMSG: gnss_comm/GnssObsMsg\n"),
            std::string::npos);
  EXPECT_NE(definition["gnss_comm/GnssMeasMsg"].find("\nMSG: gnss_comm/GnssTimeMsg\n"),
            std::string::npos);
  EXPECT_EQ(definition["sensor_msgs/Imu"], ros::message_traits::definition<sensor_msgs::Imu>());
}

TEST(BagWriter, FieldValuesRoundTrip) {
  const fs::path dir = fresh_dir("values");
  const std::string path = (dir / "sample.bag").string();
  const Sample s;
  write_sample(path, s, BagCompression::lz4);

  rosbag::Bag bag(path, rosbag::bagmode::Read);
  int imu_index = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const std::string& topic = m.getTopic();
    if (topic == "/livox/imu") {
      auto msg = m.instantiate<sensor_msgs::Imu>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(msg->header.seq, static_cast<std::uint32_t>(imu_index));
      EXPECT_EQ(msg->header.frame_id, "livox_frame");
      EXPECT_EQ(ros_ns(msg->header.stamp), s.stamp + imu_index * 5'000'000);
      EXPECT_EQ(ros_ns(m.getTime()), ros_ns(msg->header.stamp));
      EXPECT_EQ(msg->angular_velocity.y, -0.02);
      EXPECT_EQ(msg->orientation_covariance[0], -1.0);
      EXPECT_DOUBLE_EQ(msg->linear_acceleration.z, imu_index == 0 ? 9.81 : 9.81 / 9.80665);
      ++imu_index;
    } else if (topic == "/livox/avia/lidar" || topic == "/livox/mid360/lidar") {
      std::uint64_t timebase = 0;
      std::vector<std::uint32_t> offsets;
      std::vector<int> reflectivity, line, tag;
      std::vector<float> x;
      std::string frame;
      auto collect = [&](const auto& msg) {
        timebase = msg->timebase;
        frame = msg->header.frame_id;
        EXPECT_EQ(ros_ns(msg->header.stamp), s.stamp);
        EXPECT_EQ(msg->point_num, 3u);
        for (const auto& p : msg->points) {
          offsets.push_back(p.offset_time);
          reflectivity.push_back(p.reflectivity);
          line.push_back(p.line);
          tag.push_back(p.tag);
          x.push_back(p.x);
        }
      };
      if (topic == "/livox/avia/lidar") {
        auto msg = m.instantiate<livox_ros_driver::CustomMsg>();
        ASSERT_TRUE(msg);
        collect(msg);
      } else {
        auto msg = m.instantiate<livox_ros_driver2::CustomMsg>();
        ASSERT_TRUE(msg);
        collect(msg);
      }
      EXPECT_EQ(timebase, static_cast<std::uint64_t>(s.stamp));
      EXPECT_EQ(frame, "livox_frame");
      EXPECT_EQ(offsets, (std::vector<std::uint32_t>{0, 62500000, 93750000}));
      EXPECT_EQ(reflectivity, (std::vector<int>{13, 255, 0}));
      EXPECT_EQ(line, (std::vector<int>{3, 15, 0}));
      EXPECT_EQ(tag, (std::vector<int>{0x10, 0, 0x10}));
      EXPECT_EQ(x, (std::vector<float>{1.5f, 10.f, 1.5f}));
    } else if (topic == "/velodyne_points") {
      auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      ASSERT_TRUE(msg);
      ASSERT_EQ(msg->fields.size(), 6u);
      EXPECT_EQ(msg->fields[4].name, "ring");
      EXPECT_EQ(msg->fields[4].datatype, sensor_msgs::PointField::UINT16);
      EXPECT_EQ(msg->fields[5].name, "time");
      EXPECT_EQ(msg->fields[5].offset, 18u);
      EXPECT_EQ(msg->point_step, 22u);
      EXPECT_EQ(msg->width, 3u);
      ASSERT_EQ(msg->data.size(), 66u);
      float y = 0.f, t = 0.f;
      std::uint16_t ring = 0;
      std::memcpy(&y, &msg->data[22 + 4], 4);
      std::memcpy(&ring, &msg->data[22 + 16], 2);
      std::memcpy(&t, &msg->data[22 + 18], 4);
      EXPECT_EQ(y, -2.25f);
      EXPECT_EQ(ring, 15);
      EXPECT_EQ(t, 0.0625f);
    } else if (topic == "/camera/color/image_raw/compressed") {
      auto msg = m.instantiate<sensor_msgs::CompressedImage>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(msg->format, "jpeg");
      EXPECT_EQ(msg->data, s.jpeg);
      EXPECT_EQ(ros_ns(msg->header.stamp), s.stamp + 1000);
    } else if (topic == "/ublox_driver/range_meas") {
      auto msg = m.instantiate<gnss_comm::GnssMeasMsg>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(ros_ns(m.getTime()), s.epoch.t.to_utc_ns());
      ASSERT_EQ(msg->meas.size(), 3u);  // G05 (2 signals), R07, C20; J01 skipped
      const auto& g = msg->meas[0];
      const WeekTow wt = s.epoch.t.to_week_tow();
      EXPECT_EQ(g.time.week, static_cast<std::uint32_t>(wt.week));
      EXPECT_EQ(g.time.tow, wt.tow);
      EXPECT_EQ(g.sat, 5u);
      EXPECT_EQ(g.freqs, (std::vector<double>{1575.42e6, 1227.60e6}));
      EXPECT_EQ(g.code, (std::vector<std::uint8_t>{1, 17}));  // CODE_L1C, CODE_L2L
      EXPECT_EQ(g.psr, (std::vector<double>{21234567.125, 21234569.5}));
      EXPECT_EQ(g.cp, (std::vector<double>{111589123.5, 0.0}));
      EXPECT_EQ(g.psr_std, (std::vector<double>{0.32, 0.0}));
      EXPECT_EQ(g.dopp, (std::vector<double>{-1234.5, -1234.5}));
      EXPECT_EQ(g.LLI, (std::vector<std::uint8_t>{kLliSlip, kLliHalfCycle}));
      EXPECT_EQ(g.status, (std::vector<std::uint8_t>{0x07, 0x01}));
      EXPECT_EQ(g.CN0[0], 45.0);
      EXPECT_EQ(msg->meas[1].sat, 32u + 7u);
      EXPECT_EQ(msg->meas[1].freqs[0], 1602e6 - 4 * 0.5625e6);
      EXPECT_EQ(msg->meas[2].sat, 32u + 27u + 38u + 20u);
      EXPECT_EQ(msg->meas[2].code[0], 47);  // CODE_L1I, ublox_driver's B1I
    } else if (topic == "/ublox_driver/ephem") {
      auto msg = m.instantiate<gnss_comm::GnssEphemMsg>();
      ASSERT_TRUE(msg);
      if (msg->sat == 5u) {
        EXPECT_EQ(ros_ns(m.getTime()), s.gps.ttr.to_utc_ns());
        EXPECT_EQ(msg->week, 2320u);
        EXPECT_EQ(msg->toe_tow, 122400.0);
        EXPECT_EQ(msg->toe.week, 2320u);
        EXPECT_EQ(msg->ttr.tow, 122400.0 - 3600.0);
        EXPECT_EQ(msg->iodc, 301u);
        EXPECT_EQ(msg->ura, 2.0);  // URA index 0
        EXPECT_EQ(msg->A, 26559700.0);
        EXPECT_EQ(msg->tgd0, -1.1e-8);
        EXPECT_EQ(msg->cis, -4e-8);
      } else {
        EXPECT_EQ(msg->sat, 32u + 27u + 38u + 20u);
        EXPECT_EQ(ros_ns(m.getTime()), s.stamp);
        EXPECT_EQ(msg->week, 2320u);  // GPS week/tow of toe, not BDT's
        EXPECT_EQ(msg->toe_tow, 122400.0);
        EXPECT_EQ(msg->ura, 4.0);  // URA index 2
        EXPECT_EQ(msg->tgd1, 2.2e-9);
      }
    } else if (topic == "/ublox_driver/glo_ephem") {
      auto msg = m.instantiate<gnss_comm::GnssGloEphemMsg>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(msg->sat, 39u);
      EXPECT_EQ(msg->freqo, -4);
      EXPECT_EQ(msg->toe.tow, 123300.0);
      EXPECT_EQ(msg->ttr.tow, 122400.0);
      EXPECT_EQ(msg->ura, 2.5);  // F_T 2
      EXPECT_EQ(msg->pos_y, -9876543.0);
      EXPECT_EQ(msg->vel_x, 1234.5);
      EXPECT_EQ(msg->acc_z, 3e-6);
      EXPECT_EQ(msg->tau_n, -3.5e-5);
      EXPECT_EQ(msg->gamma, 9.1e-13);
      EXPECT_EQ(msg->age, 2u);
      EXPECT_EQ(ros_ns(m.getTime()), s.glo.tof.to_utc_ns());
    } else if (topic == "/ublox_driver/iono_params") {
      auto msg = m.instantiate<gnss_comm::StampedFloat64Array>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(msg->data, (std::vector<double>{1.1e-8, 2.2e-8, -5.9e-8, -1.2e-7, 1.0e5, 1.2e5,
                                                -6.5e4, -3.9e5}));
      // GPS time counted from 1970, 18 s ahead of UTC in 2024.
      EXPECT_EQ(ros_ns(msg->header.stamp), s.gps.ttr.to_utc_ns() + 18 * Time::kNsPerSecond);
    } else if (topic == "/ublox_driver/receiver_lla") {
      auto msg = m.instantiate<sensor_msgs::NavSatFix>();
      ASSERT_TRUE(msg);
      EXPECT_EQ(msg->latitude, 35.13469901);
      EXPECT_EQ(msg->longitude, 136.97757549);
      EXPECT_EQ(msg->altitude, 104.8626);
      EXPECT_EQ(msg->status.status, 3);
      EXPECT_EQ(msg->status.service, 0);
      EXPECT_EQ(msg->position_covariance_type, sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN);
    }
  }
  EXPECT_EQ(imu_index, 2);
}

// Python rosbag rebuilds every message class from the stored definition text (genpy.dynamic)
// and computes its md5sum from that text: equal md5sums prove text and md5sum belong together.
// rosbag caches classes by md5sum, so livox_ros_driver2/CustomMsg messages come back as the
// livox_ros_driver class (same md5sum, same layout): the check regenerates every connection's
// class itself as well.
const char* kPythonCheck = R"PY(
import io
import sys

import genpy.dynamic
import rosbag

expected = dict(arg.split("=", 1) for arg in sys.argv[2:])
bag = rosbag.Bag(sys.argv[1])
info = bag.get_type_and_topic_info()
for topic, want in expected.items():
    msg_type, count = want.split(":")
    got = info.topics.get(topic)
    assert got is not None, "missing topic " + topic
    assert got.msg_type == msg_type, (topic, got.msg_type)
    assert got.message_count == int(count), (topic, got.message_count)
assert set(info.topics) == set(expected), sorted(info.topics)
n = 0
classes = {}
for topic, msg, t, header in bag.read_messages(return_connection_header=True):
    header = {k: v.decode() if isinstance(v, bytes) else v for k, v in header.items()}
    if topic not in classes:
        name = header["type"]
        cls = genpy.dynamic.generate_dynamic(name, header["message_definition"])[name]
        assert cls._md5sum == header["md5sum"], (topic, cls._md5sum, header["md5sum"])
        assert cls._full_text == header["message_definition"], topic
        classes[topic] = cls
    assert type(msg)._md5sum == header["md5sum"], (topic, type(msg)._md5sum, header["md5sum"])
    assert type(msg)._type.split("/")[1] == header["type"].split("/")[1], (topic, type(msg)._type)
    n += 1
    if topic == "/livox/mid360/lidar":
        assert [p.offset_time for p in msg.points] == [0, 62500000, 93750000]
        assert msg.points[1].reflectivity == 255 and msg.points[0].tag == 0x10
    if topic == "/ublox_driver/range_meas":
        assert [m.sat for m in msg.meas] == [5, 39, 117], [m.sat for m in msg.meas]
        assert list(msg.meas[0].code) == [1, 17]
    if topic == "/ublox_driver/glo_ephem":
        assert msg.freqo == -4 and msg.pos_x == 12345678.0
    if topic == "/ublox_driver/iono_params":
        assert len(msg.data) == 8 and msg.data[4] == 1.0e5
# Each connection's own class reads its bytes back exactly.
for topic, raw, t in bag.read_messages(raw=True):
    data = raw[1]
    buf = io.BytesIO()
    classes[topic]().deserialize(data).serialize(buf)
    assert buf.getvalue() == data, topic
print("OK %d messages" % n)
)PY";

std::string run(const std::string& command, int& status) {
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    status = -1;
    return output;
  }
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  status = ::pclose(pipe);
  return output;
}

TEST(BagWriter, PythonRosbagReadsEveryMessage) {
  int status = 0;
  run("/usr/bin/python3 -c 'import rosbag' 2>&1", status);
  if (status != 0) GTEST_SKIP() << "Debian's python3-rosbag is not importable by /usr/bin/python3";

  const fs::path dir = fresh_dir("python");
  for (const BagCompression compression : {BagCompression::none, BagCompression::lz4}) {
    const std::string path = (dir / "sample.bag").string();
    write_sample(path, Sample(), compression);
    const fs::path script = dir / "check.py";
    std::ofstream(script) << kPythonCheck;
    std::ostringstream command;
    command << "/usr/bin/python3 -B " << script << " " << path;
    for (const auto& [topic, expected] : kTopics) {
      command << " " << topic << "=" << expected.type << ":" << expected.count;
    }
    command << " 2>&1";
    const std::string output = run(command.str(), status);
    EXPECT_EQ(status, 0) << output;
    EXPECT_NE(output.find("OK 12 messages"), std::string::npos) << output;
    EXPECT_EQ(output.find("WARNING"), std::string::npos) << output;
  }
}

TEST(BagWriter, UnwritablePathIsNamed) {
  const fs::path dir = fresh_dir("unwritable");
  std::ofstream(dir / "plain_file") << "x";
  const std::string path = (dir / "plain_file" / "out.bag").string();
  try {
    BagWriter writer(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(BagWriter("/proc/livgo_no_such_dir/out.bag"), InputError);
}

TEST(BagWriter, AFullDiskIsAnErrorNotATermination) {
  // /dev/full takes the open and fails every write (ENOSPC): the chunk flush, the index at
  // close and the bag's own destructor all hit it. Before, the destructor's throw terminated
  // the program (`livgo eval suite` on a full disk).
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const Sample s;
  for (const BagCompression compression : {BagCompression::lz4, BagCompression::none}) {
    bool failed = false;
    try {
      BagWriter writer("/dev/full", compression);
      for (int k = 0; k < 200000; ++k) writer.write_imu("/imu", s.imu, s.stamp + k * 5000000LL);
      writer.close();
    } catch (const Error& e) {
      failed = true;
      EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(failed);
  }
}

TEST(BagWriter, RejectsBadStampsAndWritesAfterClose) {
  const fs::path dir = fresh_dir("misuse");
  BagWriter writer((dir / "a.bag").string());
  const Sample s;
  EXPECT_THROW(writer.write_imu("/imu", s.imu, 0), Error);
  EXPECT_THROW(writer.write_imu("/imu", s.imu, -5), Error);
  EXPECT_THROW(writer.write_imu("/imu", s.imu, std::int64_t{1} << 62), Error);
  writer.write_imu("/imu", s.imu, s.stamp);
  // An epoch with nothing gnss_comm can number writes nothing.
  GnssEpoch only_qzss;
  only_qzss.t = s.epoch.t;
  only_qzss.observations = {s.epoch.observations[2]};
  EXPECT_EQ(writer.write_gnss_meas("/meas", only_qzss), 0u);
  rtk::KeplerEphemeris qzss = s.gps;
  qzss.sat = {GnssSystem::qzss, 1};
  EXPECT_FALSE(writer.write_ephemeris("/ephem", qzss));
  EXPECT_EQ(writer.message_count(), 1u);
  writer.close();
  writer.close();
  EXPECT_THROW(writer.write_imu("/imu", s.imu, s.stamp), Error);
}

TEST(GnssCommConventions, SatelliteNumbers) {
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::gps, 1}), 1u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::gps, 32}), 32u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::glonass, 1}), 33u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::glonass, 27}), 59u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::galileo, 1}), 60u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::galileo, 38}), 97u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::beidou, 1}), 98u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::beidou, 63}), 160u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::gps, 33}), 0u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::qzss, 1}), 0u);
  EXPECT_EQ(gnss_comm_sat_no({GnssSystem::sbas, 20}), 0u);
  for (std::uint32_t n = 1; n <= 160; ++n) {
    const auto sat = satellite_from_gnss_comm(n);
    ASSERT_TRUE(sat) << n;
    EXPECT_EQ(gnss_comm_sat_no(*sat), n);
  }
  EXPECT_FALSE(satellite_from_gnss_comm(0));
  EXPECT_FALSE(satellite_from_gnss_comm(161));
}

TEST(GnssCommConventions, CodesAndUra) {
  EXPECT_EQ(gnss_comm_code(GnssSystem::gps, {{'1', 'C'}}), 1);
  EXPECT_EQ(gnss_comm_code(GnssSystem::gps, {{'2', 'L'}}), 17);
  EXPECT_EQ(gnss_comm_code(GnssSystem::galileo, {{'7', 'Q'}}), 28);
  EXPECT_EQ(gnss_comm_code(GnssSystem::glonass, {{'2', 'C'}}), 14);
  EXPECT_EQ(gnss_comm_code(GnssSystem::beidou, {{'2', 'I'}}), 47);
  EXPECT_EQ(gnss_comm_code(GnssSystem::beidou, {{'7', 'I'}}), 27);
  EXPECT_EQ(gnss_comm_code(GnssSystem::gps, {{'9', 'Z'}}), 0);
  for (const GnssSystem system : {GnssSystem::gps, GnssSystem::galileo, GnssSystem::beidou}) {
    for (int code = 1; code <= 48; ++code) {
      const auto rinex = rinex_code_from_gnss_comm(system, static_cast<std::uint8_t>(code));
      ASSERT_TRUE(rinex);
      const std::uint8_t back = gnss_comm_code(system, *rinex);
      if (system == GnssSystem::beidou && (code == 40 || code == 41)) {
        EXPECT_EQ(back, code + 7);
      } else {
        EXPECT_EQ(back, code) << code;
      }
    }
  }
  EXPECT_FALSE(rinex_code_from_gnss_comm(GnssSystem::gps, 0));
  EXPECT_FALSE(rinex_code_from_gnss_comm(GnssSystem::gps, 49));

  EXPECT_DOUBLE_EQ(gnss_comm_ura_m(GnssSystem::gps, 1), std::pow(2.0, 1.5));
  EXPECT_EQ(gnss_comm_ura_m(GnssSystem::gps, 6), 16.0);
  EXPECT_DOUBLE_EQ(gnss_comm_ura_m(GnssSystem::galileo, 60), 0.7);
  EXPECT_EQ(gnss_comm_ura_m(GnssSystem::galileo, 255), -1.0);
  EXPECT_EQ(gnss_comm_ura_m(GnssSystem::glonass, 7), 12.0);
  for (const GnssSystem system : {GnssSystem::gps, GnssSystem::beidou, GnssSystem::glonass}) {
    for (int i = 0; i < 15; ++i) {
      EXPECT_EQ(ura_index_from_gnss_comm(system, gnss_comm_ura_m(system, i)), i);
    }
  }
  for (int i = 0; i < 125; ++i) {
    EXPECT_EQ(
        ura_index_from_gnss_comm(GnssSystem::galileo, gnss_comm_ura_m(GnssSystem::galileo, i)), i);
  }
  EXPECT_EQ(ura_index_from_gnss_comm(GnssSystem::glonass, -1.0), 15);
}

TEST(GnssCommConventions, StampClocks) {
  const Time t = Time::from_utc_calendar(2024, 6, 24, 8, 20, 0.0);
  EXPECT_EQ(ros_stamp_from_utc(t), 1719217200LL * Time::kNsPerSecond);
  EXPECT_EQ(ros_stamp_from_gpst(t), (1719217200LL + 18) * Time::kNsPerSecond);
}

}  // namespace
}  // namespace livgo::rosmsg
