#pragma once
// The simulated world: triangle meshes of primitives (terrain, boxes, cylinders, spheres) with
// procedural textures, ray-cast with Embree. Every sensor of the simulator sees the same
// geometry: LiDAR ranges, camera pixels and GNSS lines of sight all come from cast() and
// occluded(). Embree stays out of this header.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace livgo::sim {

enum class Texture { plain, checker, stripes, bricks, noise };

struct Material {
  Texture texture = Texture::plain;  // plain = textureless
  double albedo = 0.5;               // mean reflectance in [0, 1]
  double contrast = 0.4;             // texture amplitude around the albedo
  double scale_m = 0.5;              // pattern period
};

struct Hit {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, facing the ray origin
  int material = -1;
  bool valid() const { return material >= 0; }
};

class World {
 public:
  World();
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  int add_material(const Material& material);

  // An axis-aligned-in-yaw box: centre of the bottom face, size (x, y, z), yaw about z.
  void add_box(const Eigen::Vector3d& bottom_center, const Eigen::Vector3d& size, double yaw,
               int material);
  void add_cylinder(const Eigen::Vector3d& bottom_center, double radius, double height,
                    int material, int segments = 24);
  void add_sphere(const Eigen::Vector3d& center, double radius, int material, int rings = 12);
  // Height field z = height(x, y) over [x0, x0 + nx*cell] x [y0, y0 + ny*cell].
  void add_terrain(double x0, double y0, double cell, int nx, int ny,
                   const std::vector<double>& heights /* (nx+1)*(ny+1), row-major in y */,
                   int material);
  // A flat ground quad at height z.
  void add_ground(double x0, double y0, double x1, double y1, double z, int material);

  // Builds the acceleration structure; no more geometry after this.
  void commit();

  // Nearest hit along the ray within (min_range, max_range); direction need not be unit.
  Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double min_range,
           double max_range) const;
  // True if anything lies on the segment from `from` to `to`.
  bool occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

  // Reflectance of a surface point in [0, 1] (procedural texture of the hit's material).
  double albedo(const Hit& hit) const;

  size_t num_triangles() const;
  const Material& material(int id) const { return materials_.at(static_cast<size_t>(id)); }

 private:
  void add_mesh(const std::vector<Eigen::Vector3d>& vertices,
                const std::vector<Eigen::Vector3i>& triangles, int material);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Material> materials_;
};

}  // namespace livgo::sim
