#pragma once
// Raw GNSS observables of a u-blox F9P-like receiver (two bands per system: GPS L1 C/A + L2C,
// GLONASS G1 + G2, Galileo E1 + E5b, BeiDou B1I + B2I) from the broadcast ephemerides in a
// Navigation, with their ground truth. Per satellite and signal (f, wavelength lambda):
//
//   P   = rho + c (dtr - dts) + isb + b_sat(f) + I1 (f1/f)^2 + T + nlos + mp_P + e_P
//   Phi = rho + c (dtr - dts) + isb            - I1 (f1/f)^2 + T + nlos + mp_L + e_L
//   L   = Phi / lambda + N
//   D   = -(d Phi / dt) / lambda + e_D      (RINEX/RTKLIB sign: range rate = -lambda D)
//
// rho: geometric range with the Sagnac term exactly as RTKLIB's geodist, from the satellite at
// the transmission time (the light time iterated to convergence, including the modelled L1
// group delays and the NLOS extra path) to the antenna at the reception time; dts the
// broadcast satellite clock with relativity (rtk::satellite_state); b_sat the broadcast
// TGD/BGD of the signal (rtk::satellite_code_bias_m); I1 the Klobuchar L1 delay times
// (1 + residual), T Saastamoinen plus a residual; N a random integer per track. D is the
// exact time derivative of the noise-free Phi (central difference over +-10 ms), so it
// includes the clock drifts, atmosphere rates and multipath rate.
//
// Receiver time: the epoch's time tag t is receiver clock time, on the scenario grid. The
// receiver clock runs dtr ahead of GPST, so the signals were received at GPST t - dtr, where
// the antenna is taken at antenna_ecef - velocity * dtr. dtr random-walks (bias and drift)
// and, like u-blox receivers, jumps by 1 ms at times (random, or when |dtr| passes the
// threshold): the time tags stay on the grid, so code AND phase jump by c * 1 ms (plus the
// change of geometry over 1 ms) while Doppler does not; no LLI is set for it (u-blox does not).
//
// enable_noise = false removes every random error (measurement noise, C/N0 jitter, clock
// random walk, ionosphere/troposphere residuals, multipath); the discrete events (ambiguities,
// cycle slips, clock jumps, NLOS on blocked lines of sight) keep their own options, and the
// truth reports them, so a noise-free epoch can be recomputed exactly.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/time.hpp"

namespace livgo::sim {

// What the world's ray-caster reports for one antenna-to-satellite ray.
struct LineOfSight {
  bool blocked = false;
  // False where no reflected path can reach the antenna (under a roof, indoors): a blocked
  // satellite is then lost, never NLOS.
  bool reflection_possible = true;
  double wall_distance_m = std::numeric_limits<double>::infinity();  // nearest reflecting surface
};
using VisibilityFunction = std::function<LineOfSight(const Eigen::Vector3d& antenna_ecef,
                                                     const Eigen::Vector3d& satellite_ecef)>;

struct GnssSimOptions {
  int rate_hz = 10;  // 1-20
  std::vector<std::string> systems{"G", "R", "E", "C"};
  double elevation_mask_deg = 10.0;
  long long seed = 1;
  bool enable_noise = true;

  // Measurement noise, 1 sigma, elevation-dependent: clamp(min / sin(el), min, max).
  double code_sigma_min_m = 0.3;
  double code_sigma_max_m = 3.0;
  double phase_sigma_min_m = 0.002;
  double phase_sigma_max_m = 0.003;
  double doppler_sigma_min_hz = 0.03;
  double doppler_sigma_max_hz = 0.1;

  // Injected failures, for robustness tests (scenario seconds): `outages` [start, end, ...]
  // drop every observation; `nlos_injections` [start, end, extra_path_m, fraction, ...] delay
  // code and carrier of that fraction of the tracked satellites (every k-th by number) by the
  // extra path, as a reflection would (Doppler unchanged: the extra path is constant).
  std::vector<double> outages;
  std::vector<double> nlos_injections;

  // C/N0 = base + gain sin(el) + second-band offset - NLOS penalty + jitter, dB-Hz.
  double cn0_base_dbhz = 30.0;
  double cn0_elevation_gain_db = 20.0;
  double cn0_second_band_offset_db = -3.0;
  double cn0_sigma_db = 1.0;

  // Receiver clock: bias random walk (white frequency noise), drift random walk, 1 ms jumps.
  double clock_initial_bias_s = 2.5e-4;
  double clock_initial_drift_sps = 1.5e-7;
  double clock_bias_noise_s_per_sqrt_s = 3e-10;
  double clock_drift_noise_sps_per_sqrt_s = 2e-10;
  bool clock_jumps = true;
  double clock_jump_rate_per_hour = 2.0;
  double clock_jump_threshold_s = 1e-3;  // |dtr| beyond this always jumps back

  // Inter-system biases (code and phase) relative to GPS, m.
  double isb_glonass_m = 25.0;
  double isb_galileo_m = 4.0;
  double isb_beidou_m = -12.0;

  // Atmosphere residuals: the Klobuchar delay is off by this fraction (RMS, slowly varying,
  // half common to all satellites); Saastamoinen by a slowly varying zenith residual (RMS)
  // mapped with 1/sin(el).
  double iono_residual_fraction = 0.3;
  double tropo_residual_zenith_m = 0.03;

  // Blocked lines of sight: received as NLOS with this probability (drawn per blockage
  // episode), else lost. NLOS adds a constant extra path per episode to code and phase.
  double nlos_probability = 0.5;
  double nlos_extra_path_min_m = 5.0;
  double nlos_extra_path_max_m = 150.0;
  double nlos_cn0_penalty_db = 10.0;

  // Multipath from the nearest wall (distance d < max): amplitude * exp(-d / decay), with the
  // phase of the reflected path 2 d cos(el) / lambda.
  double multipath_code_amplitude_m = 1.5;
  double multipath_phase_amplitude_m = 0.008;
  double multipath_decay_m = 15.0;
  double multipath_max_distance_m = 60.0;

  // Cycle slips per signal; a fraction is flagged with LLI, the rest go unflagged.
  double cycle_slip_rate_per_hour = 1.0;
  double cycle_slip_flagged_fraction = 0.7;

  void bind(ConfigSection& s);
};

struct GnssSignalTruth {
  std::array<char, 2> code{{'1', 'C'}};
  double frequency_hz = 0.0;
  double ambiguity_cycles = 0.0;  // integer N in L = Phi / lambda + N
  bool new_track = false;         // first epoch of this track (LLI set)
  bool slipped = false;           // N changed since the previous epoch within the track
  bool slip_flagged = false;      // ... and the receiver set LLI for it
  double code_bias_m = 0.0;       // b_sat(f)
  double iono_m = 0.0;            // I1 (f1/f)^2 used (code +, phase -)
  double code_multipath_m = 0.0;
  double phase_multipath_m = 0.0;
  double code_noise_m = 0.0;
  double phase_noise_m = 0.0;
  double doppler_noise_hz = 0.0;
};

struct GnssSatelliteTruth {
  SatelliteId sat;
  bool above_mask = false;
  bool blocked = false;   // the ray-caster blocked the direct path
  bool nlos = false;      // blocked, but received by a reflection
  bool received = false;  // observations present in the epoch
  double wall_distance_m = std::numeric_limits<double>::infinity();
  double nlos_extra_path_m = 0.0;
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  Time transmit_time;  // GPST (ns; the exact value is within 0.5 ns)
  Eigen::Vector3d satellite_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d satellite_velocity_ecef = Eigen::Vector3d::Zero();
  double satellite_clock_s = 0.0;
  double geometric_range_m = 0.0;
  double iono_l1_model_m = 0.0, iono_l1_m = 0.0;  // Klobuchar / with residual
  double tropo_model_m = 0.0, tropo_m = 0.0;      // Saastamoinen / with residual
  std::vector<GnssSignalTruth> signals;           // of a received satellite
};

struct GnssEpochTruth {
  Time t;                              // receiver time tag
  double receiver_clock_bias_s = 0.0;  // dtr: signals received at GPST t - dtr
  double receiver_clock_drift_sps = 0.0;
  bool clock_jumped = false;                               // a 1 ms jump since the previous epoch
  Eigen::Vector3d antenna_ecef = Eigen::Vector3d::Zero();  // at reception
  std::array<double, kNumClockSystems> inter_system_bias_m{};  // by ClockSystem
  std::vector<GnssSatelliteTruth> satellites;  // with an ephemeris and above the horizon
};

struct GnssSimEpoch {
  GnssEpoch epoch;  // observations sorted by satellite, then band
  GnssEpochTruth truth;
};

class GnssSimulator {
 public:
  // Throws Error on invalid options (rate outside 1-20 Hz, negative sigmas, min > max,
  // probabilities outside [0, 1], unknown systems).
  GnssSimulator(const GnssSimOptions& options, std::shared_ptr<const rtk::Navigation> navigation);
  ~GnssSimulator();
  GnssSimulator(GnssSimulator&&) noexcept;
  GnssSimulator& operator=(GnssSimulator&&) noexcept;

  // One epoch at receiver time tag t (increasing from call to call), the antenna's true ECEF
  // position and velocity at scenario time t, and the world's line-of-sight test (empty:
  // open sky). Deterministic for a seed and the same sequence of calls.
  GnssSimEpoch simulate(Time t, const Eigen::Vector3d& antenna_ecef,
                        const Eigen::Vector3d& antenna_velocity_ecef,
                        const VisibilityFunction& visibility = {});

  double interval_s() const;
  const GnssSimOptions& options() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The two signals simulated per system (RINEX 3 codes without the type letter).
std::array<std::array<char, 2>, 2> simulated_signals(GnssSystem system);

}  // namespace livgo::sim
