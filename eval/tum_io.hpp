#pragma once
// Trajectories in the TUM text format: one pose per line, `t x y z qx qy qz qw`, with t in GPS
// seconds since 1980-01-06 and the pose mapping body coordinates into the world (ENU) frame.
// Lines starting with '#' are comments; `# livgo enu origin: LAT LON H` records the geodetic
// origin of the ENU frame (what `livgo simulate` writes), so that trajectories expressed at
// different origins can be compared.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy/enu_frame.hpp"
#include "core/time.hpp"

namespace livgo::eval {

struct StampedPose {
  Time time;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit, body to world

  Eigen::Isometry3d pose() const;
};

// What a TUM file holds: poses with strictly increasing times and, when declared, the ENU origin.
struct Trajectory {
  std::vector<StampedPose> poses;
  std::optional<geo::Geodetic> enu_origin;
};

// Throws InputError "FILE:LINE: ..." for a malformed line (field count, number syntax, zero or
// non-finite quaternion), a malformed origin comment or a time not after the previous one;
// "FILE: ..." when the file cannot be read or holds no pose. Quaternions are normalised. Times
// are read digit by digit into integer ns, so `1400000000.123456789` keeps its last digit.
Trajectory read_tum(const std::string& path);
// The same, from a stream; `source_name` stands for the file in messages.
Trajectory parse_tum(std::istream& in, const std::string& source_name);

// Writes the origin comment (when set) and one line per pose: time to the ns, positions to the
// nm, quaternions with 12 decimals. Throws Error when the file cannot be written.
void write_tum(const std::string& path, const Trajectory& trajectory);
void write_tum(std::ostream& out, const Trajectory& trajectory);

}  // namespace livgo::eval
