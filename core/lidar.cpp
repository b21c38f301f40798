#include "core/lidar.hpp"

#include <algorithm>

namespace livgo {

Time LidarScan::end() const {
  float last = 0.f;
  for (const auto& p : points) last = std::max(last, p.time_offset);
  return start.add_seconds(last);
}

}  // namespace livgo
