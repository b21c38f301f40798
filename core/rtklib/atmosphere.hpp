#pragma once
// Thin wrappers on RTKLIB's atmosphere models and look angles: the formulas the simulator
// uses to make observables are the ones the GNSS engine corrects them with.
#include <Eigen/Core>

#include "core/rtklib/ephemeris.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

struct AzEl {
  double azimuth_rad = 0.0;  // from north, clockwise, [0, 2 pi)
  double elevation_rad = 0.0;
};

// Look angles from a receiver to a satellite (RTKLIB ecef2pos + satazel, WGS84).
AzEl azimuth_elevation(const Eigen::Vector3d& receiver_ecef, const Eigen::Vector3d& satellite_ecef);

// Klobuchar slant ionospheric delay on GPS L1 (1575.42 MHz), m (RTKLIB ionmodel). `t` is the
// receive time (GPST); 0 at or below the horizon. All-zero parameters make RTKLIB use its
// built-in 2004-01-01 set.
double klobuchar_delay_l1_m(const KlobucharParameters& parameters, Time t,
                            const Eigen::Vector3d& receiver_ecef, const AzEl& look);

// First-order ionospheric delay scales with 1/f^2: delay(f) = delay(L1) * (f_L1 / f)^2. The
// code is delayed, the carrier phase advanced by the same amount.
double iono_scale_from_l1(double frequency_hz);

// Saastamoinen slant tropospheric delay with RTKLIB's standard atmosphere (tropmodel), m;
// relative humidity as pntpos uses (0.7). 0 at or below the horizon, below -100 m or above
// 10 km.
constexpr double kStandardRelativeHumidity = 0.7;
double saastamoinen_delay_m(Time t, const Eigen::Vector3d& receiver_ecef, const AzEl& look,
                            double relative_humidity = kStandardRelativeHumidity);

// GPS L1 carrier frequency, Hz.
constexpr double kFrequencyL1 = 1.57542e9;

}  // namespace livgo::rtk
