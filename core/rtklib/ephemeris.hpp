#pragma once
// Broadcast ephemerides as plain values (no rtklib.h): the shape RTKLIB's eph_t / geph_t and
// gnss_comm's GnssEphemMsg / GnssGloEphemMsg share. The simulator makes them, the bag writer
// and reader carry them, Navigation turns them into RTKLIB's nav_t.
#include <Eigen/Core>

#include "core/gnss.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

// Keplerian broadcast ephemeris of GPS, Galileo, BeiDou, QZSS (IS-GPS-200 parameters).
struct KeplerEphemeris {
  SatelliteId sat;
  Time toe;   // time of ephemeris (GPST)
  Time toc;   // time of clock (GPST)
  Time ttr;   // transmission time of the message (GPST)
  int week = 0;  // GPS week of toe (system week for GAL/BDS as RTKLIB keeps it in eph_t)
  double toe_tow = 0.0;  // toe as seconds in week of the system's time
  int iode = 0, iodc = 0;
  int health = 0;  // 0 = healthy
  int code = 0;    // GPS: codes on L2; GAL: data source; BDS: data source
  int ura = 0;     // URA index
  double A = 0.0;  // semi-major axis, m
  double e = 0.0, i0 = 0.0, omg = 0.0, OMG0 = 0.0, M0 = 0.0;  // rad
  double delta_n = 0.0, OMG_dot = 0.0, i_dot = 0.0;            // rad/s
  double cuc = 0.0, cus = 0.0, crc = 0.0, crs = 0.0, cic = 0.0, cis = 0.0;
  double af0 = 0.0, af1 = 0.0, af2 = 0.0;  // s, s/s, s/s^2
  double tgd0 = 0.0, tgd1 = 0.0;           // s
  double fit_hours = 4.0;
};

// GLONASS broadcast ephemeris: state vector in PZ-90 (treated as ECEF) at toe.
struct GlonassEphemeris {
  SatelliteId sat;
  Time toe;  // GPST
  Time tof;  // message frame time, GPST
  int frequency_channel = 0;  // k in [-7, 6]
  int iode = 0, health = 0, age = 0, ura = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2 (luni-solar)
  double tau_n = 0.0;        // clock bias, s (RTKLIB sign: satellite clock = -tau_n + gamma*dt)
  double gamma = 0.0;        // relative frequency bias
  double delta_tau_n = 0.0;  // L1-L2 delay, s
};

// Klobuchar ionosphere parameters {a0..a3, b0..b3} as broadcast by GPS.
struct KlobucharParameters {
  double alpha[4] = {0, 0, 0, 0};
  double beta[4] = {0, 0, 0, 0};
};

}  // namespace livgo::rtk
