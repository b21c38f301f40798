#include "sim/jpeg.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace livgo::sim {

std::vector<std::uint8_t> encode_jpeg(const Image& image, int quality) {
  if (!image.valid()) throw Error("encode_jpeg: image buffer does not match its size");
  const int type = image.encoding == PixelEncoding::mono8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat view(image.height, image.width, type, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgr;
  if (image.encoding == PixelEncoding::rgb8) {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);  // OpenCV encodes BGR
  } else {
    bgr = view;
  }
  std::vector<std::uint8_t> out;
  if (!cv::imencode(".jpg", bgr, out, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw Error("encode_jpeg: OpenCV could not encode the image");
  return out;
}

}  // namespace livgo::sim
