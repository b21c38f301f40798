// Bad input never takes the process down: each case gives a clear error naming the file (and
// line or position), or a counted drop while the rest of the log stays usable.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "core/error.hpp"
#include "core/rtklib/rinex_writer.hpp"
#include "ingest/inspect.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/ros_conversions.hpp"
#include "ingest/rosbag_source.hpp"
#include "rosmsg/bag_writer.hpp"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

using test::all_of;
using test::fresh_dir;
using test::options_for;
using test::read_all;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const Time kT0 = Time::from_utc_calendar(2024, 6, 24, 8, 20, 0.0);
const std::int64_t kStamp = rosmsg::ros_stamp_from_utc(kT0);

LidarScan scan_of(std::size_t n, float offset_step = 1e-5f) {
  LidarScan scan;
  scan.start = kT0;
  for (std::size_t i = 0; i < n; ++i) {
    LidarPoint p;
    p.x = 1.0f + i;
    p.y = 2.0f;
    p.z = 3.0f;
    p.time_offset = offset_step * static_cast<float>(i);
    scan.points.push_back(p);
  }
  return scan;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void dump(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A bag of several chunks: IMU samples between large scans.
std::string write_multichunk_bag(const std::filesystem::path& dir) {
  const std::string path = (dir / "multi.bag").string();
  rosmsg::BagWriter w(path);
  for (int k = 0; k < 12; ++k) {
    const std::int64_t stamp = kStamp + k * 100'000'000LL;
    w.write_livox("/livox/avia/lidar", scan_of(30000), stamp);
    for (int i = 0; i < 20; ++i) {
      ImuSample imu;
      imu.accel = {0, 0, 9.8};
      w.write_imu("/livox/avia/imu", imu, stamp + i * 5'000'000LL);
    }
  }
  w.close();
  return path;
}

TEST(BadInput, TruncatedBagIsAClearErrorNamingTheFile) {
  const auto dir = fresh_dir("truncated");
  const std::string path = write_multichunk_bag(dir);
  const std::string bytes = slurp(path);
  dump(path, bytes.substr(0, bytes.size() / 2));  // a recording cut short: no index
  try {
    RosbagSource source(path, options_for(RigTopics{}));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reindex"), std::string::npos) << e.what();
  }
  EXPECT_THROW(inspect_file(path, {}), InputError);
  dump(path, "");  // empty file
  EXPECT_THROW(RosbagSource(path, options_for(RigTopics{})), InputError);
  EXPECT_THROW(RosbagSource((dir / "missing.bag").string(), options_for(RigTopics{})), InputError);
}

TEST(BadInput, CorruptChunkCostsOnlyItsMessagesCounted) {
  const auto dir = fresh_dir("corrupt_chunk");
  const std::string path = write_multichunk_bag(dir);
  std::string bytes = slurp(path);
  // The fourth chunk's compression field becomes unknown.
  std::size_t at = 0;
  for (int k = 0; k < 4; ++k) at = bytes.find("compression=none", at + 1);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 16, "compression=junk");
  dump(path, bytes);
  RosbagSource source(path, options_for(RigTopics{}));
  const auto messages = read_all(source);
  EXPECT_GT(messages.size(), 12u * 21u / 2);
  EXPECT_LT(messages.size(), 12u * 21u);
  const SourceSummary& s = source.summary();
  EXPECT_EQ(s.total_read(), 12u * 21u);
  EXPECT_EQ(s.total_delivered(), messages.size());
  EXPECT_EQ(s.total_dropped(), s.total_read() - messages.size());
  ASSERT_EQ(source.summary().errors.size(), 1u);
  EXPECT_NE(source.summary().errors[0].find(path), std::string::npos);
  EXPECT_NE(source.summary().errors[0].find("corrupt"), std::string::npos);
  // inspect counts sensor messages from the index (it does not decode them): still complete.
  const SourceReport report = inspect_file(path, {});
  ASSERT_EQ(report.topics.size(), 2u);
  EXPECT_EQ(report.topics[0].count, 240u);
  EXPECT_FALSE(report.topics[0].decoded);
  // With decoding it shows what `livgo map` would lose, and says why.
  InspectOptions decode;
  decode.decode = options_for(RigTopics{});
  const SourceReport decoded = inspect_file(path, decode);
  std::size_t dropped = 0, delivered = 0;
  for (const auto& t : decoded.topics) {
    ASSERT_TRUE(t.decoded) << t.topic;
    EXPECT_EQ(t.decoded->read, t.count) << t.topic;
    delivered += t.decoded->delivered;
    for (const auto& [reason, n] : t.decoded->dropped) dropped += n;
  }
  EXPECT_EQ(delivered, messages.size());
  EXPECT_EQ(dropped, s.total_dropped());
  ASSERT_FALSE(decoded.errors.empty());
  EXPECT_NE(decoded.errors.back().find("corrupt"), std::string::npos);
}

TEST(BadInput, CorruptRecordsInsideAChunkAreCounted) {
  const auto dir = fresh_dir("corrupt_record");
  const std::string path = write_multichunk_bag(dir);
  std::string bytes = slurp(path);
  // Garbage over a stretch in the middle of the file (record headers and data alike).
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 4096; ++i) bytes[i] = '\xff';
  dump(path, bytes);
  RosbagSource source(path, options_for(RigTopics{}));
  const auto messages = read_all(source);
  EXPECT_GT(messages.size(), 0u);
  EXPECT_EQ(source.summary().total_read(), 12u * 21u);
  EXPECT_EQ(source.summary().total_dropped() + messages.size(), 12u * 21u);
  for (const auto& m : messages) {
    if (const auto* scan = std::get_if<LidarScan>(&m.data)) {
      for (const auto& p : scan->points) ASSERT_TRUE(std::isfinite(p.x));
    }
  }
}

TEST(BadInput, UnknownTypeOnAConfiguredTopicIsCountedAndTheRestRead) {
  const auto path = (fresh_dir("wrong_type") / "wrong.bag").string();
  {
    rosmsg::BagWriter w(path);
    for (int i = 0; i < 3; ++i)  // a NavSatFix where the IMU should be
      w.write_navsatfix("/livox/avia/imu", 31.0, 121.0, 10.0, kStamp + i);
    w.write_livox("/livox/avia/lidar", scan_of(10), kStamp);
  }
  RosbagSource source(path, options_for(RigTopics{}));
  const auto messages = read_all(source);
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<LidarScan>(messages[0].data));
  const SourceSummary& s = source.summary();
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_NE(s.errors[0].find("/livox/avia/imu"), std::string::npos) << s.errors[0];
  EXPECT_NE(s.errors[0].find("sensor_msgs/NavSatFix"), std::string::npos) << s.errors[0];
  EXPECT_EQ(s.topics.at("/livox/avia/imu")
                .dropped.at("unsupported message type "
                            "sensor_msgs/NavSatFix"),
            3u);
}

TEST(BadInput, NonFiniteValuesEmptyScansAndBadImagesAreCounted) {
  const auto path = (fresh_dir("values") / "values.bag").string();
  {
    rosmsg::BagWriter w(path);
    LidarScan scan = scan_of(10);
    scan.points[3].x = std::numeric_limits<float>::quiet_NaN();
    scan.points[7].z = std::numeric_limits<float>::infinity();
    w.write_livox("/livox/avia/lidar", scan, kStamp);
    w.write_livox("/livox/avia/lidar", scan_of(0), kStamp + 100'000'000);  // empty scan
    LidarScan all_nan = scan_of(2);
    for (auto& p : all_nan.points) p.y = std::numeric_limits<float>::quiet_NaN();
    w.write_livox("/livox/avia/lidar", all_nan, kStamp + 200'000'000);
    ImuSample good, bad_gyro, bad_accel;
    bad_gyro.gyro.x() = kNaN;
    bad_accel.accel.z() = kInf;
    w.write_imu("/livox/avia/imu", good, kStamp);
    w.write_imu("/livox/avia/imu", bad_gyro, kStamp + 5'000'000);
    w.write_imu("/livox/avia/imu", bad_accel, kStamp + 10'000'000);
    const RigTopics topics;
    w.write_compressed_image(topics.camera, {}, kStamp);  // zero-size image
    w.write_compressed_image(
        topics.camera,
        {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0x00, 0x01, 0x02, 0xFF, 0xD9},
        kStamp + 1);  // undecodable JPEG
    w.write_compressed_image(topics.camera, std::vector<std::uint8_t>(5000, 0x42), kStamp + 2);
  }
  RosbagSourceOptions options = options_for(RigTopics{});
  options.accel_unit = AccelUnit::mps2;
  RosbagSource source(path, options);
  const auto messages = read_all(source);
  const auto scans = all_of<LidarScan>(messages);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].points.size(), 8u);
  for (const auto& p : scans[0].points) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.z));
  EXPECT_EQ(all_of<ImuSample>(messages).size(), 1u);
  EXPECT_EQ(all_of<Image>(messages).size(), 0u);
  const SourceSummary& s = source.summary();
  const TopicSummary& lidar = s.topics.at("/livox/avia/lidar");
  EXPECT_EQ(lidar.removed.at("non-finite point"), 4u);
  EXPECT_EQ(lidar.dropped.at("empty scan"), 2u);
  EXPECT_EQ(s.topics.at("/livox/avia/imu").dropped.at("non-finite IMU value"), 2u);
  const TopicSummary& camera = s.topics.at("/camera/color/image_raw/compressed");
  EXPECT_EQ(camera.dropped.at("zero-size image"), 1u);
  EXPECT_EQ(camera.dropped.at("undecodable image (format 'jpeg')"), 2u);
  EXPECT_EQ(s.total_dropped(), 7u);
  EXPECT_EQ(s.total_read(), 9u);
}

TEST(BadInput, MalformedPointCloud2AndImagesAreRejected) {
  ConversionNotes notes;
  sensor_msgs::PointCloud2 cloud;
  cloud.width = 1000;
  cloud.height = 1000;
  cloud.point_step = 16;
  cloud.row_step = 16000;
  sensor_msgs::PointField f;
  f.datatype = sensor_msgs::PointField::FLOAT32;
  f.count = 1;
  for (const char* name : {"x", "y", "z"}) {
    f.name = name;
    cloud.fields.push_back(f);
    f.offset += 4;
  }
  cloud.data.resize(100);  // far shorter than width x height x point_step
  EXPECT_FALSE(lidar_from_pointcloud2(cloud, 18.0, notes));
  EXPECT_NE(notes.rejected.find("shorter"), std::string::npos);
  cloud.fields.pop_back();  // no z
  notes = {};
  EXPECT_FALSE(lidar_from_pointcloud2(cloud, 18.0, notes));
  EXPECT_NE(notes.rejected.find("x/y/z"), std::string::npos);

  sensor_msgs::Image image;
  image.encoding = "rgb8";
  image.width = 4;
  image.height = 4;
  image.step = 12;
  image.data.resize(20);
  notes = {};
  EXPECT_FALSE(image_from_ros(image, 18.0, notes));
  image.width = 0;
  notes = {};
  EXPECT_FALSE(image_from_ros(image, 18.0, notes));
  EXPECT_EQ(notes.rejected, "zero-size image");
  image.encoding = "16UC1";
  notes = {};
  EXPECT_FALSE(image_from_ros(image, 18.0, notes));
  EXPECT_NE(notes.rejected.find("16UC1"), std::string::npos);
}

TEST(BadInput, MalformedGnssCommMessagesAreCounted) {
  gnss_comm::GnssMeasMsg meas;
  gnss_comm::GnssObsMsg obs;
  obs.sat = 5;
  obs.time.week = 2320;
  obs.time.tow = 1000.0;
  obs.freqs = {1575.42e6};
  obs.CN0 = {40};
  obs.LLI = {0};
  obs.code = {1};
  obs.psr = {2e7};
  obs.psr_std = {1};
  obs.cp = {1e8};
  obs.cp_std = {0.01};
  obs.dopp = {100};
  obs.dopp_std = {0.1};
  obs.status = {0x07};
  gnss_comm::GnssObsMsg short_arrays = obs;
  short_arrays.sat = 6;
  short_arrays.psr.clear();
  gnss_comm::GnssObsMsg unknown = obs;
  unknown.sat = 999;
  gnss_comm::GnssObsMsg bad_code = obs;
  bad_code.sat = 7;
  bad_code.code = {200};
  meas.meas = {obs, short_arrays, unknown, bad_code};
  ConversionNotes notes;
  const auto epoch = epoch_from_gnss_comm(meas, notes);
  ASSERT_TRUE(epoch);
  EXPECT_EQ(epoch->observations.size(), 1u);
  EXPECT_EQ(notes.removed.at("signal arrays of different lengths"), 1u);
  EXPECT_EQ(notes.removed.at("unknown satellite number"), 1u);
  EXPECT_EQ(notes.removed.at("unknown signal code"), 1u);

  gnss_comm::GnssEphemMsg eph;
  eph.sat = 5;
  eph.A = kNaN;
  notes = {};
  EXPECT_FALSE(ephemeris_from_gnss_comm(eph, notes));
  EXPECT_FALSE(notes.rejected.empty());
  gnss_comm::GnssGloEphemMsg glo;
  glo.sat = 40;
  glo.freqo = 9;
  notes = {};
  EXPECT_FALSE(glonass_ephemeris_from_gnss_comm(glo, notes));
  gnss_comm::StampedFloat64Array iono;
  iono.data = {1, 2, 3};
  notes = {};
  EXPECT_FALSE(iono_from_gnss_comm(iono, 18.0, notes));
  // Bytes that are not a message.
  const std::uint8_t junk[] = {0xFF, 0xFF, 0xFF, 0x7F, 1, 2, 3};
  EXPECT_FALSE(deserialize_message<livox_ros_driver::CustomMsg>(junk, sizeof junk));
}

using test::small_obs_file;

TEST(BadInput, MalformedRinexEpochLineNamesFileAndLine) {
  const auto dir = fresh_dir("rinex_malformed");
  const std::string path = (dir / "bad.obs").string();
  rtk::write_rinex_obs(path, small_obs_file());
  std::string text = slurp(path);
  std::size_t at = text.find("\n>");
  at = text.find("\n>", at + 1);  // second epoch line
  ASSERT_NE(at, std::string::npos);
  const std::size_t line =
      static_cast<std::size_t>(std::count(text.begin(), text.begin() + at + 1, '\n')) + 1;
  text.replace(at + 1, 12, "> 2024 1X 24");
  dump(path, text);
  RinexObsSource source(path);
  const auto epochs = read_all(source);
  EXPECT_GE(epochs.size(), 2u);
  EXPECT_LE(epochs.size(), 4u);
  ASSERT_EQ(source.summary().errors.size(), 1u);
  EXPECT_NE(source.summary().errors[0].find(path + ":" + std::to_string(line)), std::string::npos)
      << source.summary().errors[0] << " expected line " << line;

  // Not RINEX at all, and RINEX of the wrong kind.
  dump(path, "garbage\n");
  try {
    RinexObsSource junk(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RinexNavSource({path}), InputError);
  EXPECT_THROW(inspect_file(path, {}), InputError);
}

TEST(BadInput, ObservationsWithoutEphemerisAreCounted) {
  const auto dir = fresh_dir("no_ephemeris");
  const std::string obs = (dir / "gnss.obs").string();
  rtk::write_rinex_obs(obs, small_obs_file());
  const std::string bag = (dir / "eph.bag").string();
  {
    rosmsg::BagWriter w(bag);
    rtk::KeplerEphemeris eph;  // G05 only: E11 has none
    eph.sat = {GnssSystem::gps, 5};
    eph.toe = Time::from_week_tow(2320, 122400.0);
    eph.toc = eph.toe;
    eph.ttr = eph.toe.add_ns(-3600 * Time::kNsPerSecond);
    eph.A = 26559700.0;
    w.write_ephemeris("/ublox_driver/ephem", eph);
  }
  const auto reports = inspect_files({obs, bag}, {});
  ASSERT_EQ(reports.size(), 2u);
  const GnssStats& g = reports[0].gnss;
  EXPECT_TRUE(g.checked_ephemerides);
  EXPECT_EQ(g.epochs, 4u);
  EXPECT_EQ(g.satellites_without_ephemeris, (std::set<std::string>{"E11"}));
  EXPECT_EQ(g.observations_without_ephemeris, 4u);
  ASSERT_FALSE(reports[0].errors.empty());
  EXPECT_NE(reports[0].errors.back().find("without an ephemeris"), std::string::npos);
  EXPECT_EQ(reports[1].gnss.ephemerides.at('G'), 1u);
}

}  // namespace
}  // namespace livgo::ingest
