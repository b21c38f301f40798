#pragma once
// A ROS1 bag (Debian's rosbag storage) read message by message: the configured topics
// (RigTopics) converted to core types, in record-time order (header stamps may be slightly out
// of order: MergedStream's reorder window sorts them).
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "core/config.hpp"
#include "core/rig.hpp"
#include "ingest/source.hpp"

namespace livgo::ingest {

struct RosbagSourceOptions {
  RigTopics topics;
  RigTime time;
  AccelUnit accel_unit = AccelUnit::automatic;
  // Samples at the start of the IMU topic whose mean decides the unit when automatic.
  int accel_detect_samples = 200;

  // From the rig description (topics, time, imu.accel_unit).
  static RosbagSourceOptions from_rig(const RigOptions& rig);
  void bind(ConfigSection& s);
};

class RosbagSource : public Source {
 public:
  // Opens the bag and checks the configured topics' types. Throws InputError naming the file
  // when it is not a readable, indexed ROS1 bag (a bag cut short has no index: `rosbag
  // reindex` recovers it). A configured topic of a type livgo cannot read is not fatal: its
  // messages are counted as dropped and an error is recorded in the summary.
  RosbagSource(const std::string& path, const RosbagSourceOptions& options);
  ~RosbagSource() override;
  RosbagSource(const RosbagSource&) = delete;
  RosbagSource& operator=(const RosbagSource&) = delete;

  std::optional<SensorMessage> next() override;
  const SourceSummary& summary() const override;

  // Record times of the first and last readable message, in GPS time (bag time +
  // rig.time.bag_to_gps_s), from the bag's index; nullopt when no configured topic is readable.
  // What progress reporting divides by.
  std::optional<std::pair<Time, Time>> record_span() const;

  // The accelerometer unit applied (the configured one, or the detected one).
  AccelUnit accel_unit() const;
  // Every topic of the bag with its message type (configured or not).
  const std::map<std::string, std::string>& topic_types() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace livgo::ingest
