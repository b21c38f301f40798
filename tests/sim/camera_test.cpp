#include <gtest/gtest.h>

#include "sim/camera_simulator.hpp"

namespace livgo::sim {
namespace {

World textured_wall(Texture texture) {
  World world;
  const int m = world.add_material({texture, 0.5, 0.6, 0.5});
  world.add_box({10.5, 0, -20}, {1, 40, 40}, 0.0, m);
  world.commit();
  return world;
}

// Camera looking along world +x (camera z forward, x right, y down).
Eigen::Isometry3d looking_east() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return T;
}

double stddev(const Image& image) {
  double s = 0, s2 = 0;
  for (size_t i = 0; i < image.pixels.size(); i += 3) s += image.pixels[i], s2 += image.pixels[i] * image.pixels[i];
  const double n = image.pixels.size() / 3.0;
  return std::sqrt(s2 / n - (s / n) * (s / n));
}

TEST(CameraSimulator, RendersTextureAndAutoExposes) {
  CameraSimOptions options;
  options.enable_noise = false;
  options.width = 160, options.height = 120, options.fx = options.fy = 115, options.cx = 80,
  options.cy = 60;
  CameraSimulator camera(options, 1);
  const World checker = textured_wall(Texture::checker);
  CameraFrameTruth bright, dark;
  Image image;
  for (int i = 0; i < 10; ++i) image = camera.render(looking_east(), 1.0, Time(), checker, &bright);
  EXPECT_TRUE(image.valid());
  EXPECT_GT(stddev(image), 20.0);  // the checker pattern is visible
  for (int i = 0; i < 10; ++i) camera.render(looking_east(), 0.2, Time(), checker, &dark);
  EXPECT_GT(dark.exposure_ms, 3.0 * bright.exposure_ms);  // AE opens up in low light

  CameraSimulator flat_camera(options, 1);
  const Image flat = flat_camera.render(looking_east(), 1.0, Time(), textured_wall(Texture::plain), nullptr);
  EXPECT_LT(stddev(flat), 1.0);  // textureless wall, noise off
}

}  // namespace
}  // namespace livgo::sim
