#pragma once
// JPEG encoding of core images (the only simulator file that sees OpenCV).
#include <cstdint>
#include <vector>

#include "core/image.hpp"

namespace livgo::sim {

std::vector<std::uint8_t> encode_jpeg(const Image& image, int quality);

}  // namespace livgo::sim
