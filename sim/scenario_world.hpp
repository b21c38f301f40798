#pragma once
// The four built-in scenario worlds and their routes. Each builder places geometry in the ENU
// world frame and returns the route the platform follows plus labelled regions (corridor,
// canyon, tree-lined avenue) from which the scenario timeline is derived.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace livgo::sim {

// An axis-aligned region of the world with a label, e.g. the indoor corridor.
struct Region {
  std::string label;  // "corridor", "canyon", "trees"
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct ScenarioWorld {
  World world;
  std::vector<Eigen::Vector3d> route;  // waypoints; z is the height of the ground below
  bool route_is_loop = true;
  std::vector<Region> regions;
  std::vector<int> foliage_materials;  // GNSS through these is attenuated, not blocked
  std::vector<int> textureless_materials;
};

// name: campus | urban | uav | open. Throws livgo::Error for other names.
ScenarioWorld build_scenario_world(const std::string& name, unsigned seed);
const std::vector<std::string>& scenario_names();

}  // namespace livgo::sim
