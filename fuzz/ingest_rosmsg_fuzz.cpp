// Serialized ROS1 messages as they come out of a bag record -> RosWireLayout::check -> roscpp
// deserialisation -> ros_conversions, the path RosbagSource takes. The first byte picks the
// type. What the check passes must deserialise without throwing and without allocating more
// than a small multiple of the input (libFuzzer's malloc limit catches an array sized from a
// corrupt length); what it converts must hold no non-finite value.
#include <ros/serialization.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "ingest/ros_conversions.hpp"
#include "ingest/ros_wire_check.hpp"

namespace {

using livgo::ingest::ConversionNotes;
using livgo::ingest::RosWireLayout;

template <class Message>
bool decode(const std::uint8_t* data, std::size_t size, Message& msg) {
  const RosWireLayout* layout = livgo::ingest::compiled_layout<Message>();
  if (!layout) std::abort();
  if (layout->check(data, size)) return false;
  // The check passed bytes that roscpp cannot read: the check is wrong.
  if (livgo::ingest::deserialize_checked<Message>(nullptr, data, size, msg)) std::abort();
  return true;
}

void check_scan(const std::optional<livgo::LidarScan>& scan, const ConversionNotes& notes) {
  if (!scan) {
    if (notes.rejected.empty()) std::abort();  // a rejection must say why
    return;
  }
  for (const auto& p : scan->points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(p.time_offset)) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 24)) return 0;
  const std::uint8_t kind = data[0] % 5;
  ++data;
  --size;
  ConversionNotes notes;
  switch (kind) {
    case 0: {
      livox_ros_driver::CustomMsg msg;
      if (decode(data, size, msg)) check_scan(livgo::ingest::lidar_from_livox(msg, 18, notes), notes);
      break;
    }
    case 1: {
      livox_ros_driver2::CustomMsg msg;
      if (decode(data, size, msg)) check_scan(livgo::ingest::lidar_from_livox(msg, 18, notes), notes);
      break;
    }
    case 2: {
      sensor_msgs::PointCloud2 msg;
      if (decode(data, size, msg)) {
        check_scan(livgo::ingest::lidar_from_pointcloud2(msg, 18, notes), notes);
      }
      break;
    }
    case 3: {
      gnss_comm::GnssMeasMsg msg;
      if (decode(data, size, msg)) {
        const auto epoch = livgo::ingest::epoch_from_gnss_comm(msg, notes);
        if (!epoch && notes.rejected.empty()) std::abort();
      }
      break;
    }
    default: {
      sensor_msgs::Image msg;
      if (decode(data, size, msg)) {
        const auto image = livgo::ingest::image_from_ros(msg, 18, notes);
        if (!image && notes.rejected.empty()) std::abort();
      }
      break;
    }
  }
  return 0;
}
