#include "sim/scenario_world.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"

namespace livgo::sim {

namespace {

struct Palette {
  int ground, grass, brick, concrete, glass, plain_wall, bark, foliage, road;
};

Palette add_palette(ScenarioWorld& s) {
  World& w = s.world;
  Palette p;
  p.ground = w.add_material({Texture::noise, 0.45, 0.5, 0.7});
  p.grass = w.add_material({Texture::noise, 0.35, 0.5, 0.3});
  p.brick = w.add_material({Texture::bricks, 0.55, 0.4, 0.5});
  p.concrete = w.add_material({Texture::checker, 0.6, 0.25, 2.0});
  p.glass = w.add_material({Texture::stripes, 0.3, 0.4, 1.5});
  p.plain_wall = w.add_material({Texture::plain, 0.7, 0.0, 1.0});
  p.bark = w.add_material({Texture::stripes, 0.3, 0.3, 0.1});
  p.foliage = w.add_material({Texture::noise, 0.25, 0.5, 0.2});
  p.road = w.add_material({Texture::noise, 0.2, 0.3, 0.5});
  s.foliage_materials.push_back(p.foliage);
  s.textureless_materials.push_back(p.plain_wall);
  return p;
}

void add_tree(World& w, const Palette& p, const Eigen::Vector3d& base, double height,
              double crown) {
  w.add_cylinder(base, 0.15 + 0.02 * height, height - crown, p.bark, 10);
  w.add_sphere(base + Eigen::Vector3d(0, 0, height - 0.6 * crown), crown, p.foliage, 8);
}

// Handheld walk: an open square ringed by buildings, a path under trees, and a 60 m indoor
// corridor (3 m wide, 3 m high, plain walls) where GNSS is lost and LiDAR degenerates along x.
ScenarioWorld campus(unsigned seed) {
  ScenarioWorld s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Palette p = add_palette(s);
  World& w = s.world;
  w.add_ground(-200, -200, 200, 200, 0.0, p.ground);
  // Buildings around the square (-30..30)^2, leaving the square open.
  // (The north-west block stands north of the corridor's axis y = 60: in line with it, its
  // facade closed the corridor's far end and made the corridor well constrained along x.)
  const double ring[][5] = {{-50, 0, 20, 60, 14}, {0, -50, 50, 20, 18}, {-45, 95, 30, 30, 12},
                            {0, 110, 40, 20, 16}, {140, 10, 30, 40, 20}, {70, 110, 30, 20, 10}};
  for (const auto& b : ring)
    w.add_box({b[0], b[1], 0}, {b[2], b[3], b[4]}, 0.0, u(rng) < 0.5 ? p.brick : p.glass);
  // The corridor along x from 40 to 100 at y = 60: walls and a ceiling, open at both ends.
  const double x0 = 40, x1 = 100, yc = 60, half = 1.5, hgt = 3.0, t = 0.3;
  w.add_box({(x0 + x1) / 2, yc - half - t / 2, 0}, {x1 - x0, t, hgt + t}, 0.0, p.plain_wall);
  w.add_box({(x0 + x1) / 2, yc + half + t / 2, 0}, {x1 - x0, t, hgt + t}, 0.0, p.plain_wall);
  w.add_box({(x0 + x1) / 2, yc, hgt}, {x1 - x0, 2 * half + 2 * t, t}, 0.0, p.plain_wall);
  // The building around the corridor (so GNSS is blocked inside, and above it).
  w.add_box({(x0 + x1) / 2, yc + half + t + 6, 0}, {x1 - x0, 12, 8}, 0.0, p.concrete);
  w.add_box({(x0 + x1) / 2, yc - half - t - 6, 0}, {x1 - x0, 12, 8}, 0.0, p.concrete);
  // Trees along the path east of the square.
  for (double x = 35; x <= 120; x += 9) {
    add_tree(w, p, {x, 12 + 2 * u(rng), 0}, 7 + 3 * u(rng), 2.5);
    add_tree(w, p, {x + 4, -10 - 2 * u(rng), 0}, 7 + 3 * u(rng), 2.5);
  }
  for (int i = 0; i < 15; ++i)
    w.add_cylinder({-25 + 50 * u(rng), -25 + 50 * u(rng), 0}, 0.08, 3.5, p.concrete, 8);  // poles
  s.route = {{0, 0, 0},    {25, 0, 0},   {120, 0, 0},  {125, 30, 0}, {110, 60, 0},
             {100, 60, 0}, {40, 60, 0},  {25, 60, 0},  {15, 35, 0},  {0, 20, 0}};
  s.regions.push_back({"corridor", {x0, yc - half, 0}, {x1, yc + half, hgt}});
  s.regions.push_back({"trees", {30, -15, 0}, {125, 16, 12}});
  return s;
}

// Vehicle: a 2.6 km loop of streets; the north street is a canyon of 30-60 m towers, the south
// an avenue under trees, the crossings open.
ScenarioWorld urban(unsigned seed) {
  ScenarioWorld s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Palette p = add_palette(s);
  World& w = s.world;
  w.add_ground(-200, -200, 1100, 600, 0.0, p.road);
  // Canyon: towers both sides of y = 400, x in [100, 800].
  for (double x = 100; x < 800; x += 45) {
    w.add_box({x + 20, 400 + 22, 0}, {38, 24, 30 + 30 * u(rng)}, 0.0, u(rng) < 0.5 ? p.glass : p.concrete);
    w.add_box({x + 20, 400 - 22, 0}, {38, 24, 30 + 30 * u(rng)}, 0.0, u(rng) < 0.5 ? p.glass : p.brick);
  }
  // Avenue of trees along y = 0.
  for (double x = 100; x < 800; x += 12) {
    add_tree(w, p, {x, 8, 0}, 10 + 3 * u(rng), 3.5);
    add_tree(w, p, {x + 6, -8, 0}, 10 + 3 * u(rng), 3.5);
  }
  // Low buildings along the east and west streets.
  for (double y = 60; y < 340; y += 40) {
    w.add_box({-25, y, 0}, {20, 30, 8 + 6 * u(rng)}, 0.0, p.brick);
    w.add_box({925, y, 0}, {20, 30, 8 + 6 * u(rng)}, 0.0, p.concrete);
  }
  s.route = {{0, 0, 0}, {900, 0, 0}, {900, 400, 0}, {0, 400, 0}};
  s.regions.push_back({"canyon", {100, 380, 0}, {800, 420, 60}});
  s.regions.push_back({"trees", {100, -10, 0}, {800, 10, 15}});
  return s;
}

// Fixed-wing UAV over gentle terrain with a few farm buildings and tree groves: a racetrack of
// 1.6 km legs flown at 75 m above ground.
ScenarioWorld uav(unsigned seed) {
  ScenarioWorld s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Palette p = add_palette(s);
  World& w = s.world;
  const int n = 120;
  const double cell = 25.0, x0 = -1000, y0 = -1000;
  std::vector<double> heights(static_cast<size_t>((n + 1) * (n + 1)));
  const double phase1 = 6.28 * u(rng), phase2 = 6.28 * u(rng);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = x0 + i * cell, y = y0 + j * cell;
      heights[static_cast<size_t>(j * (n + 1) + i)] =
          6.0 * std::sin(x / 310.0 + phase1) * std::cos(y / 270.0 + phase2) +
          3.0 * std::sin((x + y) / 130.0);
    }
  w.add_terrain(x0, y0, cell, n, n, heights, p.grass);
  auto ground_z = [&](double x, double y) {
    const int i = std::clamp(static_cast<int>((x - x0) / cell), 0, n - 1);
    const int j = std::clamp(static_cast<int>((y - y0) / cell), 0, n - 1);
    return heights[static_cast<size_t>(j * (n + 1) + i)] - 1.0;  // sink into the slope
  };
  for (int k = 0; k < 25; ++k) {
    const double x = -900 + 1800 * u(rng), y = -900 + 1800 * u(rng);
    w.add_box({x, y, ground_z(x, y)}, {15 + 20 * u(rng), 10 + 15 * u(rng), 5 + 6 * u(rng)},
              u(rng) * 3.14, u(rng) < 0.5 ? p.brick : p.concrete);
  }
  for (int k = 0; k < 60; ++k) {
    const double x = -900 + 1800 * u(rng), y = -900 + 1800 * u(rng);
    add_tree(w, p, {x, y, ground_z(x, y)}, 8 + 6 * u(rng), 3);
  }
  s.route = {{-800, -250, 0}, {800, -250, 0}, {800, 250, 0}, {-800, 250, 0}};
  return s;
}

// Open flat field, ground only: LiDAR sees height, roll and pitch, nothing else.
ScenarioWorld open_field(unsigned) {
  ScenarioWorld s;
  const Palette p = add_palette(s);
  s.world.add_ground(-500, -500, 500, 500, 0.0, p.grass);
  s.route = {{0, 0, 0}, {60, 10, 0}, {110, 60, 0}, {60, 110, 0}, {0, 90, 0}};
  return s;
}

}  // namespace

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names{"campus", "urban", "uav", "open"};
  return names;
}

ScenarioWorld build_scenario_world(const std::string& name, unsigned seed) {
  ScenarioWorld s;
  if (name == "campus") s = campus(seed);
  else if (name == "urban") s = urban(seed);
  else if (name == "uav") s = uav(seed);
  else if (name == "open") s = open_field(seed);
  else throw Error("unknown scenario '" + name + "' (expected campus, urban, uav or open)");
  s.world.commit();
  return s;
}

}  // namespace livgo::sim
