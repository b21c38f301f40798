#pragma once
// Global-shutter pinhole camera rendered from the World by ray casting: textured surfaces under
// sky + sun light, auto exposure (the true exposure time is what the estimator's inverse
// exposure state should track), scene illumination that the scenario can dim, and sensor noise.
#include <Eigen/Geometry>
#include <random>

#include "core/config.hpp"
#include "core/image.hpp"
#include "sim/world.hpp"

namespace livgo::sim {

struct CameraSimOptions {
  double rate_hz = 10.0;
  int width = 640;
  int height = 480;
  double fx = 460.0, fy = 460.0, cx = 320.0, cy = 240.0;
  double max_range_m = 300.0;
  double target_brightness = 0.45;  // auto exposure aims the mean pixel at this (0..1)
  double min_exposure_ms = 0.05, max_exposure_ms = 20.0;
  double read_noise = 0.01;          // std of additive noise, fraction of full scale
  double shot_noise_gain = 0.004;    // variance per unit signal (photon noise)
  bool enable_noise = true;

  void bind(ConfigSection& s);
};

struct CameraFrameTruth {
  double exposure_ms = 0.0;
  double illumination = 1.0;
};

class CameraSimulator {
 public:
  CameraSimulator(const CameraSimOptions& options, std::uint64_t seed);

  double period() const { return 1.0 / options_.rate_hz; }

  // Renders the view of camera pose W_T_C (camera frame: x right, y down, z forward) with the
  // scene illumination factor (1 = daylight). Returns an rgb8 image stamped t.
  Image render(const Eigen::Isometry3d& W_T_C, double illumination, Time t, const World& world,
               CameraFrameTruth* truth);

 private:
  CameraSimOptions options_;
  std::mt19937_64 rng_;
  double exposure_ms_;
};

}  // namespace livgo::sim
