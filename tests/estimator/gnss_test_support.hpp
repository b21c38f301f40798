#pragma once
// Position error statistics of a GNSS solution against a surveyed static antenna, in the ENU
// frame at the antenna (shared by the SPP and filter tests).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "core/geodesy/enu_frame.hpp"

namespace livgo::test {

struct EnuAccuracy {
  double horizontal_rms = 0.0, vertical_rms = 0.0, horizontal_max = 0.0;
  double velocity_rms = 0.0;      // of the reported ENU velocity (truth: at rest)
  double displacement_rms = 0.0;  // epoch to epoch (truth: zero)
  int epochs = 0;
  double rms_3d() const { return std::hypot(horizontal_rms, vertical_rms); }
};

class EnuErrorAccumulator {
 public:
  explicit EnuErrorAccumulator(const Eigen::Vector3d& truth_ecef)
      : enu_(geo::ecef_to_geodetic(truth_ecef)) {}
  void add(const Eigen::Vector3d& ecef, const Eigen::Vector3d* velocity_enu = nullptr) {
    const Eigen::Vector3d e = enu_.from_ecef(ecef);
    h2_ += e.head<2>().squaredNorm();
    v2_ += e.z() * e.z();
    hmax_ = std::max(hmax_, e.head<2>().norm());
    if (velocity_enu) {
      vel2_ += velocity_enu->squaredNorm();
      ++velocities_;
    }
    if (n_ > 0) {
      d2_ += (ecef - previous_).squaredNorm();
      ++displacements_;
    }
    previous_ = ecef;
    ++n_;
  }
  EnuAccuracy result() const {
    EnuAccuracy a;
    a.epochs = n_;
    if (n_ == 0) return a;
    a.horizontal_rms = std::sqrt(h2_ / n_);
    a.vertical_rms = std::sqrt(v2_ / n_);
    a.horizontal_max = hmax_;
    a.velocity_rms = std::sqrt(vel2_ / std::max(1, velocities_));
    a.displacement_rms = std::sqrt(d2_ / std::max(1, displacements_));
    return a;
  }

 private:
  geo::EnuFrame enu_;
  Eigen::Vector3d previous_ = Eigen::Vector3d::Zero();
  double h2_ = 0.0, v2_ = 0.0, hmax_ = 0.0, vel2_ = 0.0, d2_ = 0.0;
  int n_ = 0, velocities_ = 0, displacements_ = 0;
};

}  // namespace livgo::test
