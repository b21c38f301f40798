// Livox CustomMsg -> LidarScan (ros_conversions): points taken from the bytes, 19 per point as
// on the wire. The message is built field by field rather than through ROS deserialization,
// whose vector lengths would make the fuzzer measure allocation, not our decoding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "ingest/ros_conversions.hpp"

namespace {

template <class CustomMsg>
void run(const std::uint8_t* data, std::size_t size) {
  CustomMsg msg;
  std::uint32_t stamp[2] = {0, 0};
  std::memcpy(stamp, data, 8);
  msg.header.stamp.sec = stamp[0];
  msg.header.stamp.nsec = stamp[1] % 1000000000u;
  std::memcpy(&msg.point_num, data + 8, 4);
  for (std::size_t at = 12; at + 19 <= size; at += 19) {
    typename CustomMsg::_points_type::value_type p;
    std::memcpy(&p.offset_time, data + at, 4);
    std::memcpy(&p.x, data + at + 4, 4);
    std::memcpy(&p.y, data + at + 8, 4);
    std::memcpy(&p.z, data + at + 12, 4);
    p.reflectivity = data[at + 16];
    p.tag = data[at + 17];
    p.line = data[at + 18];
    msg.points.push_back(p);
  }
  livgo::ingest::ConversionNotes notes;
  const auto scan = livgo::ingest::lidar_from_livox(msg, 18.0, notes);
  if (scan) {
    if (scan->points.empty()) std::abort();
    for (const auto& p : scan->points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
          !(p.time_offset >= 0.f)) {
        std::abort();  // a silently wrong value
      }
    }
  } else if (notes.rejected.empty()) {
    std::abort();  // a rejection must say why
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 12) return 0;
  if (data[0] & 1) {
    run<livox_ros_driver2::CustomMsg>(data, size);
  } else {
    run<livox_ros_driver::CustomMsg>(data, size);
  }
  return 0;
}
