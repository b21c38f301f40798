#pragma once
// A camera image as plain bytes: OpenCV stays out of core so that every module that passes
// images around does not pay for OpenCV headers.
#include <cstdint>
#include <vector>

#include "core/time.hpp"

namespace livgo {

enum class PixelEncoding { mono8, rgb8, bgr8 };

int bytes_per_pixel(PixelEncoding encoding);

struct Image {
  Time t;  // exposure mid-point
  int width = 0;
  int height = 0;
  PixelEncoding encoding = PixelEncoding::mono8;
  std::vector<std::uint8_t> pixels;  // row-major, tightly packed: width * bytes_per_pixel

  bool valid() const {
    return width > 0 && height > 0 &&
           pixels.size() == static_cast<size_t>(width) * height * bytes_per_pixel(encoding);
  }
};

}  // namespace livgo
