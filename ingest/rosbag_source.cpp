#include "ingest/rosbag_source.hpp"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "ingest/checked_message_reader.hpp"
#include "ingest/ros_conversions.hpp"

namespace livgo::ingest {

namespace {

enum class Role { imu, lidar, camera, gnss_meas, gnss_ephem, gnss_glo_ephem, gnss_iono, gnss_fix };

const std::map<Role, std::set<std::string>>& accepted_types() {
  static const std::map<Role, std::set<std::string>> types = {
      {Role::imu, {"sensor_msgs/Imu"}},
      {Role::lidar,
       {"livox_ros_driver/CustomMsg", "livox_ros_driver2/CustomMsg", "sensor_msgs/PointCloud2"}},
      {Role::camera, {"sensor_msgs/CompressedImage", "sensor_msgs/Image"}},
      {Role::gnss_meas, {"gnss_comm/GnssMeasMsg"}},
      {Role::gnss_ephem, {"gnss_comm/GnssEphemMsg"}},
      {Role::gnss_glo_ephem, {"gnss_comm/GnssGloEphemMsg"}},
      {Role::gnss_iono, {"gnss_comm/StampedFloat64Array"}},
      {Role::gnss_fix, {"sensor_msgs/NavSatFix"}},
  };
  return types;
}

std::vector<std::pair<std::string, Role>> configured_topics(const RigTopics& t) {
  std::vector<std::pair<std::string, Role>> out = {
      {t.imu, Role::imu},
      {t.lidar, Role::lidar},
      {t.camera, Role::camera},
      {t.gnss_meas, Role::gnss_meas},
      {t.gnss_ephem, Role::gnss_ephem},
      {t.gnss_glo_ephem, Role::gnss_glo_ephem},
      {t.gnss_iono, Role::gnss_iono},
      {t.gnss_fix, Role::gnss_fix},
  };
  std::vector<std::pair<std::string, Role>> used;
  for (const auto& entry : out) {
    if (!entry.first.empty()) used.push_back(entry);
  }
  return used;
}

}  // namespace

RosbagSourceOptions RosbagSourceOptions::from_rig(const RigOptions& rig) {
  RosbagSourceOptions o;
  o.topics = rig.topics;
  o.time = rig.time;
  o.accel_unit = rig.imu.accel_unit;
  return o;
}

void RosbagSourceOptions::bind(ConfigSection& s) {
  s.field("accel_detect_samples", accel_detect_samples,
          "IMU samples at the start whose mean decides m/s^2 or g (imu.accel_unit: automatic)");
}

struct RosbagSource::Impl {
  explicit Impl(const std::string& bag_path) : path(bag_path), reader(bag_path) {}

  std::string path;
  RosbagSourceOptions options;
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  bool done = false;
  double accel_scale_value = 1.0;
  AccelUnit unit = AccelUnit::mps2;
  std::size_t corrupt_messages = 0;
  SourceSummary summary;
  std::map<std::string, std::string> type_of;  // every topic of the bag
  CheckedMessageReader reader;

  // A message read from the bag whose conversion may still be running: JPEG/PNG decoding, most
  // of a camera bag's cost, runs on worker threads while the bag reading goes on; results are
  // taken (and counted) in bag order.
  struct Converted {
    std::optional<SensorData> data;
    ConversionNotes notes;
    std::string detail;
  };
  struct Pending {
    std::string topic;
    ros::Time bag_time;
    Converted done;                  // converted in read()
    std::future<Converted> decoding;  // or still decoding (images)
    bool image() const { return decoding.valid(); }
  };
  std::deque<Pending> ahead;
  size_t images_ahead = 0;

  void check_topics(std::vector<std::string>& readable);
  void detect_unit();
  Pending read(const rosbag::MessageInstance& m);
  std::optional<SensorMessage> finish(Pending& p);
  void fail(const std::string& what) {
    summary.errors.push_back(what);
    spdlog::warn("{}", what);
    done = true;
  }
};

void RosbagSource::Impl::check_topics(std::vector<std::string>& readable) {
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) type_of[c->topic] = c->datatype;
  for (const auto& [topic, role] : configured_topics(options.topics)) {
    const auto found = type_of.find(topic);
    if (found == type_of.end()) continue;
    if (accepted_types().at(role).count(found->second)) {
      readable.push_back(topic);
      summary.topic(topic).type = found->second;
      continue;
    }
    // Unreadable but not fatal: count its messages from the index without reading them.
    rosbag::View on_topic(bag, rosbag::TopicQuery(topic));
    TopicSummary& ts = summary.topic(topic);
    ts.type = found->second;
    ts.read = on_topic.size();
    ts.dropped["unsupported message type " + found->second] = on_topic.size();
    const std::string what = path + ": topic " + topic + " has type " + found->second +
                             ", which livgo cannot read there; its " +
                             std::to_string(on_topic.size()) + " messages are skipped";
    summary.errors.push_back(what);
    spdlog::warn("{}", what);
  }
}

namespace {

template <class T>
std::optional<SensorData> wrap(std::optional<T> value) {
  if (!value) return std::nullopt;
  return SensorData(std::move(*value));
}

}  // namespace

void RosbagSource::Impl::detect_unit() {
  if (options.accel_unit != AccelUnit::automatic) {
    unit = options.accel_unit;
    accel_scale_value = accel_scale(unit);
    return;
  }
  unit = AccelUnit::mps2;
  std::vector<Eigen::Vector3d> samples;
  try {
    rosbag::View imu_view(bag, rosbag::TopicQuery(options.topics.imu));
    for (const rosbag::MessageInstance& m : imu_view) {
      if (static_cast<int>(samples.size()) >= options.accel_detect_samples) break;
      ConversionNotes notes;
      std::string detail;
      const auto msg = reader.read<sensor_msgs::Imu>(m, notes, detail);
      if (!msg) break;
      const auto& a = msg->linear_acceleration;
      samples.emplace_back(a.x, a.y, a.z);
    }
  } catch (const std::exception&) {
    // The main pass meets the same problem and records it.
  }
  if (samples.empty()) return;
  const auto detected = detect_accel_unit(samples);
  if (detected) {
    unit = *detected;
  } else {
    const std::string what = path + ": cannot tell the accelerometer unit of " +
                             options.topics.imu + " from its first samples (moving start?); " +
                             "assuming m/s^2 (set rig.imu.accel_unit)";
    summary.errors.push_back(what);
    spdlog::warn("{}", what);
  }
  accel_scale_value = accel_scale(unit);
}

RosbagSource::Impl::Pending RosbagSource::Impl::read(const rosbag::MessageInstance& m) {
  const std::string& type = m.getDataType();
  const double offset = options.time.bag_to_gps_s;
  // NavSatFix and iono stamps already in GPS time (ublox_driver) take no offset.
  const double gnss_header_offset =
      options.time.gnss_header_clock == GnssHeaderClock::gps ? 0.0 : offset;
  Pending p;
  p.topic = m.getTopic();
  p.bag_time = m.getTime();
  Converted c;
  auto& notes = c.notes;
  auto& detail = c.detail;
  auto& data = c.data;
  if (type == "sensor_msgs/Imu") {
    if (auto msg = reader.read<sensor_msgs::Imu>(m, notes, detail))
      data = wrap(imu_from_ros(*msg, offset, accel_scale_value, notes));
  } else if (type == "livox_ros_driver/CustomMsg") {
    if (auto msg = reader.read<livox_ros_driver::CustomMsg>(m, notes, detail))
      data = wrap(lidar_from_livox(*msg, offset, notes));
  } else if (type == "livox_ros_driver2/CustomMsg") {
    if (auto msg = reader.read<livox_ros_driver2::CustomMsg>(m, notes, detail))
      data = wrap(lidar_from_livox(*msg, offset, notes));
  } else if (type == "sensor_msgs/PointCloud2") {
    if (auto msg = reader.read<sensor_msgs::PointCloud2>(m, notes, detail))
      data = wrap(lidar_from_pointcloud2(*msg, offset, notes));
  } else if (type == "sensor_msgs/CompressedImage") {
    // Deserialised here (rosbag is not thread-safe), decoded on a worker.
    if (auto msg = reader.read<sensor_msgs::CompressedImage>(m, notes, detail)) {
      p.decoding = std::async(std::launch::async, [msg, offset] {
        Converted out;
        try {
          out.data = wrap(image_from_compressed(*msg, offset, out.notes));
        } catch (const std::exception& e) {  // out of memory for a huge image, say
          out.notes.rejected = "cannot decode the image";
          out.detail = e.what();
        }
        return out;
      });
      return p;
    }
  } else if (type == "sensor_msgs/Image") {
    if (auto msg = reader.read<sensor_msgs::Image>(m, notes, detail))
      data = wrap(image_from_ros(*msg, offset, notes));
  } else if (type == "gnss_comm/GnssMeasMsg") {
    if (auto msg = reader.read<gnss_comm::GnssMeasMsg>(m, notes, detail))
      data = wrap(epoch_from_gnss_comm(*msg, notes));
  } else if (type == "gnss_comm/GnssEphemMsg") {
    if (auto msg = reader.read<gnss_comm::GnssEphemMsg>(m, notes, detail))
      data = wrap(ephemeris_from_gnss_comm(*msg, notes));
  } else if (type == "gnss_comm/GnssGloEphemMsg") {
    if (auto msg = reader.read<gnss_comm::GnssGloEphemMsg>(m, notes, detail))
      data = wrap(glonass_ephemeris_from_gnss_comm(*msg, notes));
  } else if (type == "gnss_comm/StampedFloat64Array") {
    if (auto msg = reader.read<gnss_comm::StampedFloat64Array>(m, notes, detail))
      data = wrap(iono_from_gnss_comm(*msg, gnss_header_offset, notes));
  } else if (type == "sensor_msgs/NavSatFix") {
    if (auto msg = reader.read<sensor_msgs::NavSatFix>(m, notes, detail))
      data = wrap(fix_from_ros(*msg, gnss_header_offset, notes));
  } else {
    notes.rejected = "unsupported message type " + type;
  }
  p.done = std::move(c);
  return p;
}

std::optional<SensorMessage> RosbagSource::Impl::finish(Pending& p) {
  const double offset = options.time.bag_to_gps_s;
  Converted c = p.image() ? p.decoding.get() : std::move(p.done);
  auto& notes = c.notes;
  auto& data = c.data;
  const std::string& topic = p.topic;
  Time t;
  TopicSummary& ts = summary.topic(topic);
  ++ts.read;
  for (const auto& [reason, n] : notes.removed) ts.removed[reason] += n;
  if (!data) {
    ++ts.dropped[notes.rejected.empty() ? "unusable" : notes.rejected];
    if (notes.rejected == kCorruptMessage && ++corrupt_messages == 1) {
      // Once per bag: the counts say how many more.
      const std::string what = path + ": corrupt data in " + topic + " at bag time " +
                               std::to_string(p.bag_time.toSec()) + " s (" + c.detail +
                               "); such messages are dropped and counted";
      summary.errors.push_back(what);
      spdlog::warn("{}", what);
    }
    return std::nullopt;
  }
  // The stream key: the data's own time; for ephemerides the time they were received.
  switch (data->index()) {
    case 0:
      t = std::get<ImuSample>(*data).t;
      break;
    case 1:
      t = std::get<LidarScan>(*data).start;
      break;
    case 2:
      t = std::get<Image>(*data).t;
      break;
    case 3:
      t = std::get<GnssEpoch>(*data).t;
      break;
    case 6:
      t = std::get<IonoParameters>(*data).t;
      break;
    case 7:
      t = std::get<NavSatFix>(*data).t;
      break;
    default:
      t = gps_from_bag_stamp(p.bag_time, offset);
      break;
  }
  ++ts.delivered;
  return SensorMessage{t, topic, 0, std::move(*data)};
}

RosbagSource::RosbagSource(const std::string& path, const RosbagSourceOptions& options)
    : impl_(std::make_unique<Impl>(path)) {
  impl_->options = options;
  impl_->summary.path = path;
  impl_->summary.format = "rosbag1";
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such file");
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw InputError(path,
                     "ROS bag has no index (the recording was cut short?); "
                     "`rosbag reindex` can recover it");
  } catch (const rosbag::BagException& e) {
    throw InputError(path, std::string("not a readable ROS1 bag: ") + e.what() +
                               " (a bag cut short has no index: `rosbag reindex` recovers it)");
  } catch (const std::exception& e) {
    throw InputError(path, std::string("not a readable ROS1 bag: ") + e.what());
  }
  std::vector<std::string> readable;
  try {
    impl_->check_topics(readable);
    impl_->detect_unit();
    if (readable.empty()) {
      impl_->done = true;
      return;
    }
    impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(readable));
    impl_->it = impl_->view->begin();
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot read the ROS bag index: ") + e.what());
  }
}

RosbagSource::~RosbagSource() = default;

std::optional<std::pair<Time, Time>> RosbagSource::record_span() const {
  if (!impl_->view) return std::nullopt;
  const ros::Time begin = impl_->view->getBeginTime();
  const ros::Time end = impl_->view->getEndTime();
  const double offset = impl_->options.time.bag_to_gps_s;
  return std::make_pair(gps_from_bag_stamp(begin, offset), gps_from_bag_stamp(end, offset));
}

std::optional<SensorMessage> RosbagSource::next() {
  Impl& s = *impl_;
  // Read ahead until two images are decoding (or a bounded number of messages is waiting), so
  // the decoders overlap the reading; memory stays bounded by the window.
  constexpr size_t kMaxImagesAhead = 4, kMaxAhead = 1024;
  for (;;) {
    while (!s.done && s.images_ahead < kMaxImagesAhead && s.ahead.size() < kMaxAhead) {
      try {
        if (s.it == s.view->end()) {
          s.done = true;
          break;
        }
        s.ahead.push_back(s.read(*s.it));
        if (s.ahead.back().image()) ++s.images_ahead;
        ++s.it;
      } catch (const std::exception& e) {
        // Usually a corrupt chunk: rosbag cannot resynchronise inside a chunk, so the rest of
        // the bag is given up (what was read stays valid).
        s.fail(s.path + ": corrupt ROS bag data after " +
               std::to_string(s.summary.total_read() + s.ahead.size()) +
               " messages, the rest of the bag is skipped: " + e.what());
        break;
      }
    }
    if (s.ahead.empty()) return std::nullopt;
    Impl::Pending p = std::move(s.ahead.front());
    s.ahead.pop_front();
    if (p.image()) --s.images_ahead;
    if (auto out = s.finish(p)) return out;
  }
}

const SourceSummary& RosbagSource::summary() const { return impl_->summary; }

AccelUnit RosbagSource::accel_unit() const { return impl_->unit; }

const std::map<std::string, std::string>& RosbagSource::topic_types() const {
  return impl_->type_of;
}

}  // namespace livgo::ingest
