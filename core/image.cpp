#include "core/image.hpp"

namespace livgo {

int bytes_per_pixel(PixelEncoding encoding) {
  switch (encoding) {
    case PixelEncoding::mono8: return 1;
    case PixelEncoding::rgb8:
    case PixelEncoding::bgr8: return 3;
  }
  return 1;
}

}  // namespace livgo
