#include "sim/world.hpp"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "core/error.hpp"

namespace livgo::sim {

namespace {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;   // double copy: hits are refined in double
  std::vector<Eigen::Vector3i> triangles;
  int material = 0;
};

// Smooth value noise in [0, 1] for the `noise` texture (hash of lattice points).
double lattice(int x, int y, int z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) *
                    19349663u ^ static_cast<std::uint32_t>(z) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return (h & 0xffffu) / 65535.0;
}

double value_noise(const Eigen::Vector3d& p) {
  const Eigen::Vector3d f = p.array().floor();
  const Eigen::Vector3d t = p - f;
  const Eigen::Vector3d s = t.array() * t.array() * (3.0 - 2.0 * t.array());
  const int x = static_cast<int>(f.x()), y = static_cast<int>(f.y()), z = static_cast<int>(f.z());
  double out = 0.0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? s.x() : 1 - s.x()) * (dy ? s.y() : 1 - s.y()) *
                         (dz ? s.z() : 1 - s.z());
        out += w * lattice(x + dx, y + dy, z + dz);
      }
  return out;
}

}  // namespace

struct World::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Mesh> meshes;  // index = Embree geometry id
  bool committed = false;

  Impl() {
    device = rtcNewDevice("threads=1");
    if (!device) throw Error("cannot create the Embree ray-tracing device");
    scene = rtcNewScene(device);
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

World::World() : impl_(std::make_unique<Impl>()) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

int World::add_material(const Material& material) {
  materials_.push_back(material);
  return static_cast<int>(materials_.size()) - 1;
}

void World::add_mesh(const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<Eigen::Vector3i>& triangles, int material) {
  if (impl_->committed) throw std::logic_error("World: geometry added after commit()");
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    throw std::logic_error("World: unknown material");
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  for (size_t i = 0; i < vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(vertices[i][k]);
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  for (size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(triangles[i][k]);
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  if (id != impl_->meshes.size()) throw std::logic_error("World: unexpected Embree geometry id");
  impl_->meshes.push_back(Mesh{vertices, triangles, material});
}

void World::add_box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw,
                    int material) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 8; ++k) {
    const double x = ((k & 1) ? 0.5 : -0.5) * size.x();
    const double y = ((k & 2) ? 0.5 : -0.5) * size.y();
    const double z = (k & 4) ? size.z() : 0.0;
    v.emplace_back(c.x() + cy * x - sy * y, c.y() + sy * x + cy * y, c.z() + z);
  }
  const std::vector<Eigen::Vector3i> t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                          {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                          {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  add_mesh(v, t, material);
}

void World::add_cylinder(const Eigen::Vector3d& c, double radius, double height, int material,
                         int segments) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    v.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a), c.z());
    v.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a), c.z() + height);
  }
  v.push_back(c + Eigen::Vector3d(0, 0, height));  // top centre
  const int top = static_cast<int>(v.size()) - 1;
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    t.emplace_back(2 * i, 2 * j, 2 * i + 1);
    t.emplace_back(2 * j, 2 * j + 1, 2 * i + 1);
    t.emplace_back(2 * i + 1, 2 * j + 1, top);
  }
  add_mesh(v, t, material);
}

void World::add_sphere(const Eigen::Vector3d& center, double radius, int material, int rings) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  const int segments = 2 * rings;
  for (int r = 0; r <= rings; ++r) {
    const double polar = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double az = 2.0 * M_PI * s / segments;
      v.push_back(center + radius * Eigen::Vector3d(std::sin(polar) * std::cos(az),
                                                    std::sin(polar) * std::sin(az),
                                                    std::cos(polar)));
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      const int c = a + segments, d = b + segments;
      t.emplace_back(a, c, b);
      t.emplace_back(b, c, d);
    }
  add_mesh(v, t, material);
}

void World::add_terrain(double x0, double y0, double cell, int nx, int ny,
                        const std::vector<double>& heights, int material) {
  if (heights.size() != static_cast<size_t>((nx + 1) * (ny + 1)))
    throw std::logic_error("World::add_terrain: wrong number of heights");
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      v.emplace_back(x0 + i * cell, y0 + j * cell, heights[static_cast<size_t>(j * (nx + 1) + i)]);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      t.emplace_back(a, b, d);
      t.emplace_back(a, d, c);
    }
  add_mesh(v, t, material);
}

void World::add_ground(double x0, double y0, double x1, double y1, double z, int material) {
  add_mesh({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}}, {{0, 1, 2}, {0, 2, 3}},
           material);
}

void World::commit() {
  rtcCommitScene(impl_->scene);
  impl_->committed = true;
}

size_t World::num_triangles() const {
  size_t n = 0;
  for (const auto& m : impl_->meshes) n += m.triangles.size();
  return n;
}

Hit World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                double min_range, double max_range) const {
  const Eigen::Vector3d d = direction.normalized();
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(min_range);
  rh.ray.tfar = static_cast<float>(max_range);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(impl_->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;

  // Embree works in float (0.1 mm at 1 km); redo the ray-plane intersection in double so
  // simulated points lie on the surface to far better than the range noise.
  const Mesh& mesh = impl_->meshes[rh.hit.geomID];
  const Eigen::Vector3i& tri = mesh.triangles[rh.hit.primID];
  const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(tri[0])];
  Eigen::Vector3d n = (mesh.vertices[static_cast<size_t>(tri[1])] - a)
                          .cross(mesh.vertices[static_cast<size_t>(tri[2])] - a)
                          .normalized();
  const double denom = n.dot(d);
  double t = rh.ray.tfar;
  if (std::abs(denom) > 1e-12) t = n.dot(a - origin) / denom;
  if (denom > 0) n = -n;
  hit.distance = t;
  hit.point = origin + t * d;
  hit.normal = n;
  hit.material = mesh.material;
  return hit;
}

bool World::occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  if (length <= 0.0) return false;
  const Eigen::Vector3d d = delta / length;
  RTCRay ray;
  ray.org_x = static_cast<float>(from.x());
  ray.org_y = static_cast<float>(from.y());
  ray.org_z = static_cast<float>(from.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = 1e-3f;
  ray.tfar = static_cast<float>(length);
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf when something is hit
}

double World::albedo(const Hit& hit) const {
  const Material& m = material(hit.material);
  // Triplanar mapping: use the two world axes across the dominant normal direction.
  const Eigen::Vector3d q = hit.point / m.scale_m;
  const Eigen::Vector3d an = hit.normal.cwiseAbs();
  double u, v;
  if (an.z() >= an.x() && an.z() >= an.y()) {
    u = q.x(), v = q.y();
  } else if (an.x() >= an.y()) {
    u = q.y(), v = q.z();
  } else {
    u = q.x(), v = q.z();
  }
  double pattern = 0.0;  // in [-1, 1]
  switch (m.texture) {
    case Texture::plain: pattern = 0.0; break;
    case Texture::checker:
      pattern = ((static_cast<long>(std::floor(u)) + static_cast<long>(std::floor(v))) & 1) ? 1 : -1;
      break;
    case Texture::stripes: pattern = (static_cast<long>(std::floor(u)) & 1) ? 1 : -1; break;
    case Texture::bricks: {
      const double row = std::floor(v * 2.0);
      const double shifted = u + (static_cast<long>(row) & 1 ? 0.5 : 0.0);
      const double fu = shifted - std::floor(shifted), fv = v * 2.0 - row;
      pattern = (fu < 0.05 || fv < 0.1) ? -1.0 : 0.3 * (2.0 * lattice(static_cast<int>(std::floor(shifted)), static_cast<int>(row), 0) - 1.0);
      break;
    }
    case Texture::noise:
      pattern = 2.0 * (0.6 * value_noise(q) + 0.4 * value_noise(4.0 * q)) - 1.0;
      break;
  }
  return std::clamp(m.albedo + m.contrast * 0.5 * pattern, 0.02, 1.0);
}

}  // namespace livgo::sim
