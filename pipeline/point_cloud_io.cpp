#include "pipeline/point_cloud_io.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <cstring>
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
               const std::vector<float>& intensities, const std::vector<double>& gps_times) {
  const bool timed = !gps_times.empty();
  if (points.empty()) {
    // PCL refuses to write an empty cloud; an empty map is still a valid (empty) PLY.
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
           "property float y\nproperty float z\nproperty float intensity\n"
        << (timed ? "property double gps_time\n" : "") << "end_header\n";
    if (!out) throw Error(path + ": cannot write PLY");
    return;
  }
  // A PCLPointCloud2 carries the double time field, which no PCL point type has.
  pcl::PCLPointCloud2 cloud;
  auto field = [&](const char* name, std::uint32_t offset, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    cloud.fields.push_back(f);
  };
  field("x", 0, pcl::PCLPointField::FLOAT32);
  field("y", 4, pcl::PCLPointField::FLOAT32);
  field("z", 8, pcl::PCLPointField::FLOAT32);
  field("intensity", 12, pcl::PCLPointField::FLOAT32);
  if (timed) field("gps_time", 16, pcl::PCLPointField::FLOAT64);
  cloud.point_step = timed ? 24 : 16;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.height = 1;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(static_cast<size_t>(cloud.row_step));
  for (size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* row = cloud.data.data() + i * cloud.point_step;
    const float xyzi[4] = {points[i].x(), points[i].y(), points[i].z(),
                           i < intensities.size() ? intensities[i] : 0.f};
    std::memcpy(row, xyzi, sizeof xyzi);
    if (timed) {
      const double t = i < gps_times.size() ? gps_times[i] : 0.0;
      std::memcpy(row + 16, &t, sizeof t);
    }
  }
  pcl::PLYWriter writer;
  if (writer.write(path, cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), true, false) != 0) {
    throw Error(path + ": cannot write PLY");
  }
}

}  // namespace livgo::pipeline
