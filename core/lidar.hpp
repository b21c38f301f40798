#pragma once
#include <cstdint>
#include <vector>

#include "core/time.hpp"

namespace livgo {

// One LiDAR return in the LiDAR frame L. float keeps a 24k-point scan at under 600 kB.
struct LidarPoint {
  float x = 0.f, y = 0.f, z = 0.f;
  float intensity = 0.f;
  // Time of this return relative to the scan's start time, seconds (>= 0).
  float time_offset = 0.f;
  // Ring (spinning LiDARs) or line (Livox); 0 when the sensor gives none.
  std::uint16_t ring = 0;
  // Livox return tag (echo / confidence bits); 0 otherwise.
  std::uint8_t tag = 0;
};

struct LidarScan {
  Time start;  // time of the first return; point times are start + time_offset
  std::vector<LidarPoint> points;

  // Time of the last return: the scan's end, where undistortion moves every point to.
  Time end() const;
};

}  // namespace livgo
