// The wire check against message definitions: every type the bag source reads passes as ROS
// serialises it; wrong lengths, cut-off and padded records fail with the field named; broken
// definitions are refused; in a bag, a message claiming 100 million points is dropped before
// ROS would allocate for them.
#include "ingest/ros_wire_check.hpp"

#include <gtest/gtest.h>
#include <ros/serialization.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "rosmsg/bag_writer.hpp"
#include "rosmsg/gnss_comm/GnssEphemMsg.h"
#include "rosmsg/gnss_comm/GnssGloEphemMsg.h"
#include "rosmsg/gnss_comm/GnssMeasMsg.h"
#include "rosmsg/gnss_comm/StampedFloat64Array.h"
#include "rosmsg/livox_ros_driver/CustomMsg.h"
#include "rosmsg/livox_ros_driver2/CustomMsg.h"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

template <class Message>
std::vector<std::uint8_t> bytes_of(const Message& msg) {
  std::vector<std::uint8_t> out(ros::serialization::serializationLength(msg));
  ros::serialization::OStream stream(out.data(), static_cast<std::uint32_t>(out.size()));
  ros::serialization::serialize(stream, msg);
  return out;
}

template <class Message>
RosWireLayout layout_of() {
  std::string error;
  auto layout = RosWireLayout::parse(ros::message_traits::datatype<Message>(),
                                     ros::message_traits::definition<Message>(), &error);
  EXPECT_TRUE(layout) << error;
  if (!layout) throw std::runtime_error(error);
  return std::move(*layout);
}

template <class Message>
void expect_passes(const Message& msg) {
  const auto bytes = bytes_of(msg);
  const auto why = layout_of<Message>().check(bytes.data(), bytes.size());
  EXPECT_FALSE(why) << ros::message_traits::datatype<Message>() << ": " << *why;
}

livox_ros_driver::CustomMsg livox_scan(std::size_t n) {
  livox_ros_driver::CustomMsg msg;
  msg.header.frame_id = "livox_frame";
  msg.point_num = static_cast<std::uint32_t>(n);
  msg.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) msg.points[i].x = static_cast<float>(i);
  return msg;
}

TEST(RosWireLayout, EveryTypeTheBagSourceReadsPasses) {
  expect_passes(livox_scan(100));
  livox_ros_driver2::CustomMsg livox2;
  livox2.points.resize(7);
  expect_passes(livox2);
  sensor_msgs::PointCloud2 cloud;
  cloud.fields.resize(3);
  cloud.fields[1].name = "intensity";
  cloud.data.resize(333);
  expect_passes(cloud);
  sensor_msgs::Imu imu;
  imu.header.frame_id = "imu";
  expect_passes(imu);
  sensor_msgs::Image image;
  image.encoding = "rgb8";
  image.data.resize(12);
  expect_passes(image);
  sensor_msgs::CompressedImage jpeg;
  jpeg.format = "jpeg";
  jpeg.data.resize(99);
  expect_passes(jpeg);
  sensor_msgs::NavSatFix fix;
  expect_passes(fix);
  gnss_comm::GnssMeasMsg meas;
  meas.meas.resize(3);
  meas.meas[1].psr = {1.0, 2.0};
  meas.meas[2].code = {1, 2, 3};
  expect_passes(meas);
  expect_passes(gnss_comm::GnssEphemMsg{});
  expect_passes(gnss_comm::GnssGloEphemMsg{});
  gnss_comm::StampedFloat64Array iono;
  iono.data.resize(8);
  expect_passes(iono);
}

TEST(RosWireLayout, WrongLengthsAndCutOrPaddedRecordsFail) {
  const RosWireLayout layout = layout_of<livox_ros_driver::CustomMsg>();
  auto bytes = bytes_of(livox_scan(10));
  // header: seq 4, stamp 8, frame_id 4 + 11; timebase 8, point_num 4, lidar_id 1, rsvd 3.
  const std::size_t points_length_at = 4 + 8 + 4 + 11 + 8 + 4 + 1 + 3;
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + points_length_at, 4);
  ASSERT_EQ(length, 10u);

  auto huge = bytes;
  const std::uint32_t claim = 100'000'000;
  std::memcpy(huge.data() + points_length_at, &claim, 4);
  const auto why = layout.check(huge.data(), huge.size());
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("field points"), std::string::npos) << *why;
  EXPECT_NE(why->find("100000000"), std::string::npos) << *why;

  auto frame_id = bytes;
  const std::uint32_t long_string = 1'000'000;
  std::memcpy(frame_id.data() + 12, &long_string, 4);
  ASSERT_TRUE(layout.check(frame_id.data(), frame_id.size()));

  EXPECT_TRUE(layout.check(bytes.data(), bytes.size() - 1));  // cut off inside the last point
  EXPECT_TRUE(layout.check(bytes.data(), 3));                 // cut off inside the header
  EXPECT_TRUE(layout.check(bytes.data(), 0));
  auto padded = bytes;
  padded.push_back(0);
  const auto trailing = layout.check(padded.data(), padded.size());
  ASSERT_TRUE(trailing);
  EXPECT_NE(trailing->find("1 bytes after the end"), std::string::npos) << *trailing;
  EXPECT_FALSE(layout.check(bytes.data(), bytes.size()));

  // Variable-size elements (SatMeas with vectors): the count is checked before the walk.
  const RosWireLayout meas_layout = layout_of<gnss_comm::GnssMeasMsg>();
  gnss_comm::GnssMeasMsg meas;
  meas.meas.resize(2);
  auto meas_bytes = bytes_of(meas);
  const std::uint32_t many = 0x7fffffff;
  std::memcpy(meas_bytes.data(), &many, 4);  // GnssMeasMsg starts with its meas[] length
  const auto meas_why = meas_layout.check(meas_bytes.data(), meas_bytes.size());
  ASSERT_TRUE(meas_why);
  EXPECT_NE(meas_why->find("field meas"), std::string::npos) << *meas_why;
}

TEST(RosWireLayout, BrokenDefinitionsAreRefused) {
  std::string error;
  EXPECT_FALSE(RosWireLayout::parse("a/B", "Missing thing\n", &error));
  EXPECT_NE(error.find("a/Missing"), std::string::npos) << error;
  EXPECT_FALSE(RosWireLayout::parse("a/B", "uint8[x] data\n", &error));
  EXPECT_FALSE(RosWireLayout::parse("a/B", "uint8[ data\n", &error));
  EXPECT_FALSE(RosWireLayout::parse("a/B", "uint8\n", &error));
  const std::string self = "C c\n" + std::string(80, '=') + "\nMSG: a/C\nC inner\n";
  EXPECT_FALSE(RosWireLayout::parse("a/B", self, &error));
  EXPECT_NE(error.find("contains itself"), std::string::npos) << error;
  // Constants and comments take no bytes; fixed arrays take their count.
  const auto ok = RosWireLayout::parse(
      "a/B", "# comment\nuint8 KIND=3 # a constant\nstring NAME=x#y\nfloat64[3] v  # xyz\n",
      &error);
  ASSERT_TRUE(ok) << error;
  const std::vector<std::uint8_t> bytes(24, 0);
  EXPECT_FALSE(ok->check(bytes.data(), bytes.size()));
  EXPECT_TRUE(ok->check(bytes.data(), 23));
}

TEST(RosWireLayout, ABagMessageClaimingHugeArraysIsDroppedNotAllocated) {
  const auto dir = test::fresh_dir("wire_check");
  const std::string path = (dir / "huge.bag").string();
  const Time t0 = Time::from_utc_calendar(2024, 6, 24, 8, 20, 0.0);
  {
    rosmsg::BagWriter w(path);
    LidarScan scan;
    scan.start = t0;
    scan.points.resize(1000);
    for (std::size_t i = 0; i < scan.points.size(); ++i) scan.points[i].x = 1.0f + i;
    w.write_livox("/livox/avia/lidar", scan, rosmsg::ros_stamp_from_utc(t0));
    for (int i = 0; i < 5; ++i) {
      ImuSample imu;
      imu.t = t0.add_seconds(0.005 * i);
      imu.accel = {0, 0, 9.8};
      w.write_imu("/livox/avia/imu", imu, rosmsg::ros_stamp_from_utc(imu.t));
    }
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // point_num (1000), lidar_id, rsvd[3], then the points[] length (1000): claim 100 million.
  const std::string n1000("\xe8\x03\x00\x00", 4);
  std::size_t at = bytes.find(n1000 + std::string(4, '\0') + n1000);
  ASSERT_NE(at, std::string::npos);
  const std::uint32_t claim = 100'000'000;
  std::memcpy(bytes.data() + at + 8, &claim, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

  RosbagSource source(path, test::options_for(RigTopics{}));
  const auto messages = test::read_all(source);
  EXPECT_EQ(test::all_of<ImuSample>(messages).size(), 5u);
  EXPECT_TRUE(test::all_of<LidarScan>(messages).empty());
  const TopicSummary& lidar = source.summary().topics.at("/livox/avia/lidar");
  EXPECT_EQ(lidar.read, 1u);
  EXPECT_EQ(lidar.dropped.at("corrupt bag data (does not deserialize)"), 1u);
  ASSERT_EQ(source.summary().errors.size(), 1u);
  const std::string& error = source.summary().errors[0];
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("field points: 100000000 elements"), std::string::npos) << error;
}

}  // namespace
}  // namespace livgo::ingest
