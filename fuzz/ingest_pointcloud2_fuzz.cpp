// sensor_msgs/PointCloud2 -> LidarScan (ros_conversions): layout (width, height, steps,
// endianness, fields with names, offsets and datatypes) and point data all from the bytes, so
// the fuzzer explores inconsistent layouts. Built field by field, not through ROS
// deserialization (see ingest_custommsg_fuzz.cpp).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "ingest/ros_conversions.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kNames[] = {
      "x", "y",    "z",         "intensity",   "ring",         "time",
      "t", "line", "timestamp", "offset_time", "reflectivity", "other"};
  if (size < 10) return 0;
  sensor_msgs::PointCloud2 msg;
  std::uint16_t width = 0, row_step = 0;
  std::memcpy(&width, data, 2);
  msg.width = width;
  msg.height = data[2] % 8;
  msg.point_step = data[3];
  std::memcpy(&row_step, data + 4, 2);
  msg.row_step = row_step;
  msg.is_bigendian = data[6] & 1;
  msg.header.stamp.sec = 1719217200u + data[7];
  const std::size_t num_fields = data[8] % 12;
  std::size_t at = 9;
  for (std::size_t i = 0; i < num_fields && at + 3 <= size; ++i, at += 3) {
    sensor_msgs::PointField f;
    f.name = kNames[data[at] % 12];
    f.offset = data[at + 1];
    f.datatype = static_cast<std::uint8_t>(data[at + 2] % 10);
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.data.assign(data + std::min(at, size), data + size);
  livgo::ingest::ConversionNotes notes;
  const auto scan = livgo::ingest::lidar_from_pointcloud2(msg, 18.0, notes);
  if (scan) {
    if (scan->points.empty()) std::abort();
    for (const auto& p : scan->points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
          !std::isfinite(p.intensity) || !(p.time_offset >= 0.f)) {
        std::abort();  // a silently wrong value
      }
    }
  } else if (notes.rejected.empty()) {
    std::abort();  // a rejection must say why
  }
  return 0;
}
