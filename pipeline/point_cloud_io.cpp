#include "pipeline/point_cloud_io.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace livgo::pipeline {

namespace {
std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
}  // namespace

std::vector<Eigen::Vector3d> read_point_cloud(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "no such file");
  const std::string ext = extension(path);
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  // PCL prints its own complaints to stderr; the exception below is the message that counts.
  if (ext == ".ply") {
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  } else if (ext == ".pcd") {
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else {
    throw InputError(path, "unknown point-cloud format '" + ext + "' (expected .ply or .pcd)");
  }
  if (rc < 0) throw InputError(path, "not a readable " + ext.substr(1) + " point cloud");
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : blob.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
  }
  if (!has_x || !has_y || !has_z) throw InputError(path, "has no x, y and z fields");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d v(p.x, p.y, p.z);
    if (v.allFinite()) out.push_back(v);
  }
  if (out.empty()) throw InputError(path, "holds no finite point");
  return out;
}

void write_ply(const std::string& path, const std::vector<Eigen::Vector3f>& points,
               const std::vector<float>& intensities) {
  if (points.empty()) {
    // PCL refuses to write an empty cloud; an empty map is still a valid (empty) PLY.
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
           "property float y\nproperty float z\nproperty float intensity\nend_header\n";
    if (!out) throw Error(path + ": cannot write PLY");
    return;
  }
  pcl::PointCloud<pcl::PointXYZI> cloud;
  cloud.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    cloud[i].x = points[i].x();
    cloud[i].y = points[i].y();
    cloud[i].z = points[i].z();
    cloud[i].intensity = i < intensities.size() ? intensities[i] : 0.f;
  }
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.height = 1;
  pcl::PLYWriter writer;
  if (writer.write(path, cloud, true, false) != 0) throw Error(path + ": cannot write PLY");
}

}  // namespace livgo::pipeline
