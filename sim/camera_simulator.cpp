#include "sim/camera_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

namespace livgo::sim {

void CameraSimOptions::bind(ConfigSection& s) {
  s.field("rate_hz", rate_hz);
  s.field("width", width);
  s.field("height", height);
  s.field("fx", fx);
  s.field("fy", fy);
  s.field("cx", cx);
  s.field("cy", cy);
  s.field("max_range_m", max_range_m);
  s.field("target_brightness", target_brightness);
  s.field("min_exposure_ms", min_exposure_ms);
  s.field("max_exposure_ms", max_exposure_ms);
  s.field("read_noise", read_noise);
  s.field("shot_noise_gain", shot_noise_gain);
  s.field("enable_noise", enable_noise);
}

CameraSimulator::CameraSimulator(const CameraSimOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed), exposure_ms_(2.0) {}

Image CameraSimulator::render(const Eigen::Isometry3d& W_T_C, double illumination, Time t,
                              const World& world, CameraFrameTruth* truth) {
  const int w = options_.width, h = options_.height;
  // Radiance per pixel (before exposure): albedo under ambient sky light plus a sun term.
  std::vector<float> radiance(static_cast<size_t>(w) * h);
  const Eigen::Vector3d sun = Eigen::Vector3d(0.4, 0.3, 0.85).normalized();
  const Eigen::Matrix3d R = W_T_C.linear();
  const Eigen::Vector3d origin = W_T_C.translation();
  auto render_rows = [&](int row_begin, int row_end) {
    for (int v = row_begin; v < row_end; ++v)
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d d_C((u + 0.5 - options_.cx) / options_.fx,
                                  (v + 0.5 - options_.cy) / options_.fy, 1.0);
        const Hit hit = world.cast(origin, R * d_C, 0.05, options_.max_range_m);
        float value;
        if (!hit.valid()) {
          value = 1.6f;  // sky, brighter than any surface
        } else {
          const double light = 0.55 + 0.6 * std::max(0.0, hit.normal.dot(sun));
          value = static_cast<float>(world.albedo(hit) * light);
        }
        radiance[static_cast<size_t>(v) * w + u] = value * static_cast<float>(illumination);
      }
  };
  // Rendering dominates simulation time: split rows over the cores (the World is read-only).
  const int threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back(render_rows, h * k / threads, h * (k + 1) / threads);
  for (auto& th : pool) th.join();

  // Auto exposure from this frame's mean radiance (real cameras use the previous frames;
  // a one-frame lag would not change what the estimator sees).
  double mean = 0.0;
  for (float r : radiance) mean += r;
  mean /= static_cast<double>(radiance.size());
  const double unit_exposure_ms = 2.0;  // exposure that maps radiance 1 to full scale
  double wanted = unit_exposure_ms * options_.target_brightness / std::max(1e-6, mean);
  wanted = std::clamp(wanted, options_.min_exposure_ms, options_.max_exposure_ms);
  exposure_ms_ += 0.5 * (wanted - exposure_ms_);  // AE converges over a few frames
  const double gain = exposure_ms_ / unit_exposure_ms;

  Image image;
  image.t = t;
  image.width = w;
  image.height = h;
  image.encoding = PixelEncoding::rgb8;
  image.pixels.resize(static_cast<size_t>(w) * h * 3);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (size_t i = 0; i < radiance.size(); ++i) {
    double s = std::min(1.0, radiance[i] * gain);
    if (options_.enable_noise) {
      s += unit(rng_) * std::sqrt(options_.read_noise * options_.read_noise +
                                  options_.shot_noise_gain * s);
    }
    const auto byte = static_cast<std::uint8_t>(std::clamp(s, 0.0, 1.0) * 255.0 + 0.5);
    image.pixels[3 * i] = image.pixels[3 * i + 1] = image.pixels[3 * i + 2] = byte;
  }
  if (truth) {
    truth->exposure_ms = exposure_ms_;
    truth->illumination = illumination;
  }
  return image;
}

}  // namespace livgo::sim
