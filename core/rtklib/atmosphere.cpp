#include "core/rtklib/atmosphere.hpp"

#include <limits>

#include "core/rtklib/rtklib_internal.hpp"

namespace livgo::rtk {

namespace {

// Caller holds the lock. An epoch asks for the same receiver position several times per
// satellite (elevation, ionosphere, troposphere), and ecef2pos iterates: the last answer is
// kept (exact: reused only for bit-identical input; guarded by the adapter's lock).
void geodetic_locked(const Eigen::Vector3d& ecef, double pos[3]) {
  static Eigen::Vector3d last_ecef = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  static double last_pos[3] = {0.0, 0.0, 0.0};
  if (!(ecef.array() == last_ecef.array()).all()) {
    ecef2pos(ecef.data(), last_pos);
    last_ecef = ecef;
  }
  pos[0] = last_pos[0];
  pos[1] = last_pos[1];
  pos[2] = last_pos[2];
}

}  // namespace

AzEl azimuth_elevation(const Eigen::Vector3d& receiver_ecef,
                       const Eigen::Vector3d& satellite_ecef) {
  const Eigen::Vector3d e = (satellite_ecef - receiver_ecef).normalized();
  double pos[3], azel[2];
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  geodetic_locked(receiver_ecef, pos);
  satazel(pos, e.data(), azel);
  return AzEl{azel[0], azel[1]};
}

double klobuchar_delay_l1_m(const KlobucharParameters& parameters, Time t,
                            const Eigen::Vector3d& receiver_ecef, const AzEl& look) {
  double ion[8], pos[3];
  for (int i = 0; i < 4; ++i) {
    ion[i] = parameters.alpha[i];
    ion[4 + i] = parameters.beta[i];
  }
  const double azel[2] = {look.azimuth_rad, look.elevation_rad};
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  geodetic_locked(receiver_ecef, pos);
  return ionmodel(to_rtklib(t), ion, pos, azel);
}

double iono_scale_from_l1(double frequency_hz) {
  const double r = FREQ1 / frequency_hz;
  return r * r;
}

double saastamoinen_delay_m(Time t, const Eigen::Vector3d& receiver_ecef, const AzEl& look,
                            double relative_humidity) {
  double pos[3];
  const double azel[2] = {look.azimuth_rad, look.elevation_rad};
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  geodetic_locked(receiver_ecef, pos);
  return tropmodel(to_rtklib(t), pos, azel, relative_humidity);
}

}  // namespace livgo::rtk
