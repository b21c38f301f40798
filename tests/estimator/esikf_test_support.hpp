#pragma once
// A linear measurement of the position (what a GNSS fix amounts to), for the ESIKF and LiDAR
// tests.
#include <utility>

#include "estimator/esikf/iterated_update.hpp"

namespace livgo::test {

class PositionModel : public esikf::MeasurementModel {
 public:
  PositionModel(Eigen::Vector3d z, double variance) : z_(std::move(z)), variance_(variance) {}
  bool linearize(const esikf::State& x, bool, esikf::Linearization& out) override {
    out.columns = {esikf::idx::pos, esikf::idx::pos + 1, esikf::idx::pos + 2};
    out.residual = z_ - x.p;
    out.jacobian = Eigen::Matrix3d::Identity();
    out.variance = Eigen::Vector3d::Constant(variance_);
    return true;
  }

 private:
  Eigen::Vector3d z_;
  double variance_;
};

}  // namespace livgo::test
