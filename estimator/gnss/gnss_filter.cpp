#include "estimator/gnss/gnss_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/statistics.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"

namespace livgo::gnss {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kAnchorSize = 3 + kNumClockSystems;  // anchor position and clocks
using AnchorCross = Eigen::Matrix<double, kFilterStateSize, kAnchorSize>;
using AnchorMatrix = Eigen::Matrix<double, kAnchorSize, kAnchorSize>;
static_assert(kAnchorSize == 7, "anchor: position and one clock per ClockSystem");

size_t type_index(MeasurementType type) { return static_cast<size_t>(type); }


// The anchor block [position, clocks] of an 11-state matrix's columns.
AnchorCross anchor_columns(const FilterMatrix& M) {
  AnchorCross out;
  out.leftCols<3>() = M.middleCols<3>(kStatePosition);
  out.rightCols<kNumClockSystems>() = M.middleCols<kNumClockSystems>(kStateClock);
  return out;
}

AnchorMatrix anchor_block(const FilterMatrix& P) {
  const AnchorCross columns = anchor_columns(P);
  AnchorMatrix out;
  out.topRows<3>() = columns.middleRows<3>(kStatePosition);
  out.bottomRows<kNumClockSystems>() = columns.middleRows<kNumClockSystems>(kStateClock);
  return out;
}

// The rows of one measurement type, linearised at the prior. G is the Jacobian w.r.t. the
// TDCP anchor (empty for the other types).
struct Rows {
  std::vector<size_t> candidate;
  std::vector<Eigen::Matrix<double, 1, kFilterStateSize>> H;
  std::vector<Eigen::Matrix<double, 1, kAnchorSize>> G;
  std::vector<double> residual, variance;
  // The update weights each row with variance * inflation (pseudoranges: their errors are
  // correlated in time); the gate and the robust step judge a row by its variance alone.
  double inflation = 1.0;
  size_t size() const { return candidate.size(); }
};

struct RobustResult {
  std::vector<Outcome> outcome;  // gate, robust, used or deweighted per row
  std::vector<double> weight;
  bool applied = false;
};

// The prior of an update as a square-root factor: the filter state, joined by the TDCP anchor
// when its rows reference it (the anchor is held fixed, but its uncertainty and correlation
// with the state enter the innovation covariance exactly as in a joint update).
struct PriorFactor {
  bool with_anchor = false;
  Eigen::MatrixXd F;  // n x n with F F^T = [P X; X^T Pa] (or P); n = 11 or 18
};

// F from a pivoted LDL^T (the joint covariance is only semi-definite right after an anchor is
// taken: the anchor is then a copy of part of the state).
PriorFactor factor_prior(const FilterMatrix& P, const AnchorCross* cross,
                         const AnchorMatrix* anchor, bool with_anchor) {
  PriorFactor out;
  out.with_anchor = with_anchor;
  const int n = with_anchor ? kFilterStateSize + kAnchorSize : kFilterStateSize;
  Eigen::MatrixXd joint(n, n);
  joint.topLeftCorner<kFilterStateSize, kFilterStateSize>() = P;
  if (with_anchor) {
    joint.topRightCorner<kFilterStateSize, kAnchorSize>() = *cross;
    joint.bottomLeftCorner<kAnchorSize, kFilterStateSize>() = cross->transpose();
    joint.bottomRightCorner<kAnchorSize, kAnchorSize>() = *anchor;
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(joint);
  const Eigen::VectorXd root_d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  out.F = ldlt.transpositionsP().transpose() *
          (Eigen::MatrixXd(ldlt.matrixL()) * root_d.asDiagonal());
  return out;
}

struct WeightedSolve {
  Eigen::MatrixXd U;               // W [H G] F of the rows used
  Eigen::VectorXd w;               // their W = R^-1/2
  Eigen::LLT<Eigen::MatrixXd> llt;  // of I + U^T U
  Eigen::VectorXd dx;
  // The anchor's share of the correction (the joint update would move it too): the residual
  // after the update is r - H dx - G da, even though the anchor itself stays fixed.
  Eigen::VectorXd da;
  std::vector<size_t> rows;
};

// The correction of the rows with weight w > 0 (variance * inflation / w) from the prior.
// With y the (joint) state, F F^T its covariance, W = R^-1/2 and U = W [H G] F, the gain is
// F (I + U^T U)^-1 U^T W and the posterior F (I + U^T U)^-1 F^T: only an n x n system (n <= 18)
// whose matrix is >= I, instead of the m x m innovation covariance of ~100 signals.
bool solve_weighted(const Rows& rows, const std::vector<double>& weight, const PriorFactor& prior,
                    WeightedSolve& out) {
  out.rows.clear();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (weight[i] > 0.0) out.rows.push_back(i);
  }
  const Eigen::Index m = static_cast<Eigen::Index>(out.rows.size());
  if (m == 0) return false;
  const Eigen::Index n = prior.F.rows();
  Eigen::MatrixXd WH(m, n);  // W [H G]
  Eigen::VectorXd Wr(m), w(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const size_t i = out.rows[static_cast<size_t>(k)];
    const double variance = rows.variance[i] * rows.inflation / weight[i];
    if (!(variance > 0.0)) return false;
    w[k] = 1.0 / std::sqrt(variance);
    WH.row(k).head<kFilterStateSize>() = w[k] * rows.H[i];
    if (prior.with_anchor) WH.row(k).tail<kAnchorSize>() = w[k] * rows.G[i];
    Wr[k] = w[k] * rows.residual[i];
  }
  out.U = WH * prior.F;
  out.w = w;
  Eigen::MatrixXd M = out.U.transpose() * out.U;
  M.diagonal().array() += 1.0;
  out.llt.compute(M);
  if (out.llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd dy = prior.F * out.llt.solve(out.U.transpose() * Wr);
  out.dx = dy.head<kFilterStateSize>();
  if (prior.with_anchor) {
    out.da = dy.tail<kAnchorSize>();
  } else {
    out.da.resize(0);
  }
  return out.dx.allFinite();
}

// The joint posterior F (I + U^T U)^-1 F^T of the final solve (not of every re-weighting).
Eigen::MatrixXd joint_posterior(const PriorFactor& prior, const WeightedSolve& solve) {
  return prior.F * solve.llt.solve(prior.F.transpose());
}

// S_ii of one row: H P H^T + V, plus the anchor terms 2 H X G^T + G Pa G^T for TDCP.
double innovation_variance(const Rows& rows, size_t i, const FilterMatrix& P,
                           const AnchorCross* cross, const AnchorMatrix* anchor) {
  const Eigen::Matrix<double, kFilterStateSize, 1> Ph = P * rows.H[i].transpose();
  double s = rows.H[i].dot(Ph) + rows.variance[i];
  if (cross && anchor && !rows.G.empty()) {
    const Eigen::Matrix<double, kFilterStateSize, 1> Xg = (*cross) * rows.G[i].transpose();
    const Eigen::Matrix<double, kAnchorSize, 1> Pg = (*anchor) * rows.G[i].transpose();
    s += 2.0 * rows.H[i].dot(Xg) + rows.G[i].dot(Pg);
  }
  return s;
}

// Gate every row against the prior, then iteratively re-weight (Huber, with rejection) the
// update from the same prior, and apply the final one to x, P (and the anchor cross-covariance
// when more updates in the epoch need it).
RobustResult robust_update(const Rows& rows, const GnssFilterOptions& options,
                           ChiSquareThresholds& thresholds, FilterVector& x, FilterMatrix& P,
                           AnchorCross* cross, const AnchorMatrix* anchor) {
  RobustResult result;
  const size_t n = rows.size();
  result.outcome.assign(n, Outcome::gate);
  result.weight.assign(n, 0.0);
  if (n == 0) return result;
  const bool with_anchor = cross && anchor && !rows.G.empty();
  // Gate: each measurement alone against the prior (paper, Mode A).
  const double threshold = thresholds(1);
  std::vector<bool> gated_in(n, false);
  std::vector<double> weight(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double s = innovation_variance(rows, i, P, cross, anchor);
    gated_in[i] = s > 0.0 && rows.residual[i] * rows.residual[i] / s < threshold;
    weight[i] = gated_in[i] ? 1.0 : 0.0;
  }
  const PriorFactor prior = factor_prior(P, cross, anchor, with_anchor);
  WeightedSolve solve;
  bool ok = solve_weighted(rows, weight, prior, solve);
  // Re-weighting: every gated-in row's residual after the update, in sigmas of the
  // measurement times a robust scale of the epoch (1.4826 x the median of those, in
  // [min_robust_scale, 1]: the noise model is a generous budget, and an epoch cleaner than it
  // shows its outliers more sharply). A dropped row may come back when the solution moves.
  constexpr size_t kMinRowsForScale = 6;
  for (int iteration = 0; ok && options.robust && iteration < options.robust_iterations;
       ++iteration) {
    std::vector<double> u(n, 0.0), inliers;
    for (size_t i = 0; i < n; ++i) {
      if (!gated_in[i]) continue;
      double e = rows.residual[i] - rows.H[i].dot(solve.dx.head<kFilterStateSize>());
      if (solve.da.size() == kAnchorSize) e -= rows.G[i].dot(solve.da.head<kAnchorSize>());
      u[i] = std::abs(e) / std::sqrt(rows.variance[i]);
      inliers.push_back(u[i]);
    }
    const double scale =
        inliers.size() >= kMinRowsForScale
            ? std::clamp(1.4826 * median(inliers), options.min_robust_scale, 1.0)
            : 1.0;
    std::vector<double> next(n, 0.0);
    double change = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (!gated_in[i]) continue;
      const double ui = u[i] / scale;
      next[i] = ui <= options.huber_threshold    ? 1.0
                : ui <= options.reject_threshold ? options.huber_threshold / ui
                                                 : 0.0;
      change = std::max(change, std::abs(next[i] - weight[i]));
    }
    // Everything far off: no consensus to re-weight towards; keep the gated update.
    if (std::none_of(next.begin(), next.end(), [](double w) { return w > 0.0; })) break;
    if (change < 1e-3) break;
    weight = next;
    ok = solve_weighted(rows, weight, prior, solve);
  }
  if (!ok) return result;
  const Eigen::MatrixXd posterior = joint_posterior(prior, solve);
  if (!posterior.allFinite()) return result;
  for (size_t i = 0; i < n; ++i) {
    result.weight[i] = weight[i];
    result.outcome[i] = !gated_in[i]       ? Outcome::gate
                        : weight[i] == 0.0 ? Outcome::robust
                        : weight[i] < 1.0  ? Outcome::deweighted
                                           : Outcome::used;
  }
  x += solve.dx;
  if (cross) {
    if (with_anchor) {
      // X - K (H X + G Pa), from the joint posterior.
      *cross = posterior.topRightCorner<kFilterStateSize, kAnchorSize>();
    } else {
      // The anchor is outside these rows: cov(x+, anchor) = (I - K H) X, with the gain
      // K = F (I + U^T U)^-1 U^T W (its state rows).
      const Eigen::MatrixXd K =
          (prior.F * solve.llt.solve(solve.U.transpose())).topRows<kFilterStateSize>() *
          solve.w.asDiagonal();
      Eigen::MatrixXd HX(static_cast<Eigen::Index>(solve.rows.size()), kAnchorSize);
      for (size_t k = 0; k < solve.rows.size(); ++k)
        HX.row(static_cast<Eigen::Index>(k)) = rows.H[solve.rows[k]] * (*cross);
      *cross -= K * HX;
    }
  }
  const FilterMatrix P_post = posterior.topLeftCorner<kFilterStateSize, kFilterStateSize>();
  P = (0.5 * (P_post + P_post.transpose())).eval();
  result.applied = true;
  return result;
}

// How an SPP exclusion is reported per satellite (Exclusion::none: Outcome::none).
Outcome outcome_of_exclusion(Exclusion exclusion) {
  switch (exclusion) {
    case Exclusion::none:
      return Outcome::none;
    case Exclusion::raim:
      return Outcome::raim;
    case Exclusion::low_cn0:
    case Exclusion::low_elevation:
    case Exclusion::unhealthy:
      return Outcome::masked;
    case Exclusion::unsupported_system:
    case Exclusion::no_signal:
    case Exclusion::no_ephemeris:
      return Outcome::unavailable;
  }
  return Outcome::unavailable;
}

}  // namespace

// ---- options and names ----

void GnssFilterOptions::bind(ConfigSection& s) {
  s.field("horizontal_acceleration_psd", horizontal_acceleration_psd,
          "white horizontal acceleration of the constant-velocity model, (m/s^2)^2/Hz");
  s.field("vertical_acceleration_psd", vertical_acceleration_psd,
          "white vertical acceleration, (m/s^2)^2/Hz");
  s.field("clock_bias_psd", clock_bias_psd, "receiver clock bias random walk, m^2/s");
  s.field("clock_drift_psd", clock_drift_psd, "receiver clock drift random walk, m^2/s^3");
  s.field("inter_system_bias_psd", inter_system_bias_psd,
          "random walk of each system's clock offset from the others, m^2/s");
  s.field("initial_velocity_sigma_mps", initial_velocity_sigma_mps,
          "initial velocity sigma without Doppler, m/s");
  s.field("initial_drift_sigma_mps", initial_drift_sigma_mps,
          "initial clock drift sigma without Doppler, m/s");
  s.field("initial_clock_sigma_m", initial_clock_sigma_m,
          "sigma of a clock bias when (re)seeded, m");
  s.field("min_initial_position_sigma_m", min_initial_position_sigma_m,
          "floor of the initial position sigma, m");
  s.field("use_doppler", use_doppler, "Doppler update");
  s.field("use_tdcp", use_tdcp, "time-differenced carrier phase update");
  s.field("use_pseudorange", use_pseudorange, "pseudorange update");
  s.field("code_correlation_time_s", code_correlation_time_s,
          "code errors' correlation time: variance times max(1, tau/dt), s");
  s.field("tdcp_rate_sigma_mps", tdcp_rate_sigma_mps,
          "unmodelled TDCP error growth with the interval, m/s");
  s.section("gate", gate);
  s.field("robust", robust, "Huber re-weighting and rejection after the gate");
  s.field("huber_threshold", huber_threshold, "residuals beyond this many sigmas are deweighted");
  s.field("reject_threshold", reject_threshold, "residuals beyond this many sigmas are dropped");
  s.field("robust_iterations", robust_iterations, "re-weighting iterations");
  s.field("min_robust_scale", min_robust_scale,
          "smallest robust scale of the residuals, as a fraction of the noise model");
  s.field("clock_jump_threshold_m", clock_jump_threshold_m,
          "common pseudorange step above this is a receiver clock jump, m");
  s.field("max_rejected_fraction", max_rejected_fraction,
          "more pseudoranges rejected than this fraction: a bad epoch");
  s.field("max_bad_epochs", max_bad_epochs, "consecutive bad epochs before restarting from SPP");
  s.field("max_prediction_s", max_prediction_s,
          "longest prediction without pseudoranges before the solution is dropped, s");
  s.section("cycle_slip", cycle_slip);
}

const char* to_string(FilterStatus status) {
  switch (status) {
    case FilterStatus::no_solution:
      return "no_solution";
    case FilterStatus::initialized:
      return "initialized";
    case FilterStatus::updated:
      return "updated";
    case FilterStatus::predicted:
      return "predicted";
    case FilterStatus::reinitialized:
      return "reinitialized";
    case FilterStatus::skipped:
      return "skipped";
  }
  return "?";
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::none:
      return "none";
    case Outcome::used:
      return "used";
    case Outcome::deweighted:
      return "deweighted";
    case Outcome::unavailable:
      return "unavailable";
    case Outcome::masked:
      return "masked";
    case Outcome::raim:
      return "raim";
    case Outcome::gate:
      return "gate";
    case Outcome::robust:
      return "robust";
    case Outcome::slip:
      return "slip";
  }
  return "?";
}

void MeasurementCounts::add(Outcome outcome) {
  switch (outcome) {
    case Outcome::none:
      break;
    case Outcome::used:
      ++used;
      break;
    case Outcome::deweighted:
      ++deweighted;
      break;
    case Outcome::unavailable:
      ++unavailable;
      break;
    case Outcome::masked:
      ++masked;
      break;
    case Outcome::raim:
      ++raim;
      break;
    case Outcome::gate:
      ++gate;
      break;
    case Outcome::robust:
      ++robust;
      break;
    case Outcome::slip:
      ++slip;
      break;
  }
}

void MeasurementCounts::add(const MeasurementCounts& o) {
  used += o.used;
  deweighted += o.deweighted;
  unavailable += o.unavailable;
  masked += o.masked;
  raim += o.raim;
  gate += o.gate;
  robust += o.robust;
  slip += o.slip;
}

SatelliteOutcome::SatelliteOutcome() : innovation{{kNaN, kNaN, kNaN}} {}

const SatelliteOutcome* FilterEpoch::find(SatelliteId sat) const {
  for (const SatelliteOutcome& s : satellites) {
    if (s.sat == sat) return &s;
  }
  return nullptr;
}

// ---- the filter ----

struct GnssFilter::Candidate {
  size_t report = 0;  // index into FilterEpoch::satellites
  const SppSatellite* spp = nullptr;
  ClockSystem clock = ClockSystem::gps;
  const GnssObservation* primary = nullptr;  // the signal of the code (its Doppler, phase)
  const GnssObservation* doppler_second = nullptr;  // iono-free Doppler with it (spp option)
  SatelliteAtTransmission satellite;
  rtk::AzEl look;
  AtmosphereDelays atmosphere;       // at the predicted position
  std::optional<PseudorangeTerm> pseudorange;
  bool usable = false;               // passed SPP screening and the filter's elevation mask
};

GnssFilter::GnssFilter(const rtk::Navigation& navigation, SppOptions spp,
                       GnssFilterOptions options)
    : navigation_(navigation),
      spp_options_(std::move(spp)),
      second_signals_(parse_signals(spp_options_.second_signals, "spp.second_signals")),
      options_(std::move(options)),
      gate_thresholds_(options_.gate.probability),
      slips_(options_.cycle_slip) {}

void GnssFilter::reset() {
  initialized_ = false;
  ever_initialized_ = false;
  have_anchor_ = false;
  bad_epochs_ = 0;
  reinitializations_ = 0;
  slips_.reset();
  anchor_satellites_.clear();
}

void GnssFilter::initialize(const SppSolution& spp) {
  const GnssFilterOptions& o = options_;
  x_.setZero();
  P_.setZero();
  x_.segment<3>(kStatePosition) = spp.position_ecef;
  const double floor = o.min_initial_position_sigma_m * o.min_initial_position_sigma_m;
  P_.block<3, 3>(kStatePosition, kStatePosition) =
      spp.position_covariance + floor * Eigen::Matrix3d::Identity();
  if (spp.has_velocity) {
    x_.segment<3>(kStateVelocity) = spp.velocity_ecef;
    x_[kStateDrift] = spp.clock_drift_mps;
    P_.block<3, 3>(kStateVelocity, kStateVelocity) = spp.velocity_covariance;
    // The drift is as well determined as the vertical velocity it correlates with.
    P_(kStateDrift, kStateDrift) = spp.velocity_covariance.trace();
  } else {
    P_.block<3, 3>(kStateVelocity, kStateVelocity) =
        o.initial_velocity_sigma_mps * o.initial_velocity_sigma_mps * Eigen::Matrix3d::Identity();
    P_(kStateDrift, kStateDrift) = o.initial_drift_sigma_mps * o.initial_drift_sigma_mps;
  }
  for (int k = 0; k < kNumClockSystems; ++k) {
    clock_initialized_[static_cast<size_t>(k)] = spp.clock_estimated[static_cast<size_t>(k)];
    x_[kStateClock + k] = spp.clock_bias_m[k];
    P_(kStateClock + k, kStateClock + k) = o.initial_clock_sigma_m * o.initial_clock_sigma_m;
  }
  initialized_ = true;
  bad_epochs_ = 0;
  t_ = spp.t;
  last_pseudorange_update_ = spp.t;
}

void GnssFilter::predict(double dt, AnchorCross& anchor_cross) {
  const GnssFilterOptions& o = options_;
  FilterMatrix F = FilterMatrix::Identity();
  F.block<3, 3>(kStatePosition, kStateVelocity) = dt * Eigen::Matrix3d::Identity();
  F.block<kNumClockSystems, 1>(kStateClock, kStateDrift).setConstant(dt);

  // Acceleration noise in the local level, rotated into ECEF.
  const geo::Geodetic g = geo::ecef_to_geodetic(x_.segment<3>(kStatePosition));
  const Eigen::Matrix3d R = geo::rotation_enu_from_ecef(g.latitude_deg, g.longitude_deg);
  const Eigen::Matrix3d Qa =
      R.transpose() *
      Eigen::Vector3d(o.horizontal_acceleration_psd, o.horizontal_acceleration_psd,
                      o.vertical_acceleration_psd)
          .asDiagonal() *
      R;
  FilterMatrix Q = FilterMatrix::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  Q.block<3, 3>(kStatePosition, kStatePosition) = Qa * (dt3 / 3.0);
  Q.block<3, 3>(kStatePosition, kStateVelocity) = Qa * (dt2 / 2.0);
  Q.block<3, 3>(kStateVelocity, kStatePosition) = Qa * (dt2 / 2.0);
  Q.block<3, 3>(kStateVelocity, kStateVelocity) = Qa * dt;
  // The receiver oscillator moves every system's bias alike; only the small inter-system
  // part is independent.
  const double common = o.clock_bias_psd * dt + o.clock_drift_psd * dt3 / 3.0;
  Q.block<kNumClockSystems, kNumClockSystems>(kStateClock, kStateClock).setConstant(common);
  Q.block<kNumClockSystems, kNumClockSystems>(kStateClock, kStateClock).diagonal().array() +=
      o.inter_system_bias_psd * dt;
  Q.block<kNumClockSystems, 1>(kStateClock, kStateDrift).setConstant(o.clock_drift_psd * dt2 / 2);
  Q.block<1, kNumClockSystems>(kStateDrift, kStateClock).setConstant(o.clock_drift_psd * dt2 / 2);
  Q(kStateDrift, kStateDrift) = o.clock_drift_psd * dt;

  // cov(x_k+1^-, anchor) = F P_k^+ A^T: the prediction starts from the anchor's error.
  anchor_cross = F * anchor_columns(P_);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  P_ = (0.5 * (P_ + P_.transpose())).eval();
}

std::vector<GnssFilter::Candidate> GnssFilter::candidates(const GnssEpoch& epoch,
                                                          const SppSolution& spp,
                                                          FilterEpoch& out) const {
  const Eigen::Vector3d position = x_.segment<3>(kStatePosition);
  const rtk::KlobucharParameters klobuchar = rtk::klobuchar_parameters(navigation_);
  std::vector<Candidate> list;
  out.satellites.clear();
  for (const SppSatellite& s : spp.satellites) {
    SatelliteOutcome report;
    report.sat = s.sat;
    report.elevation_rad = s.elevation_rad;
    // Low elevation is re-masked below at the filter's position, not at the SPP's.
    const Outcome screened = s.exclusion == Exclusion::low_elevation
                                 ? Outcome::none
                                 : outcome_of_exclusion(s.exclusion);
    const size_t index = out.satellites.size();
    if (screened != Outcome::none) report.outcome.fill(screened);
    Candidate c;
    c.report = index;
    c.spp = &s;
    for (const GnssObservation& o : epoch.observations) {
      if (o.sat == s.sat && o.code == s.code.code) c.primary = &o;
    }
    if (c.primary && spp_options_.doppler_iono_free) {
      c.doppler_second = second_signal(epoch, *c.primary, second_signals_, spp_options_);
    }
    const std::optional<ClockSystem> clock = clock_system_of(s.sat.system);
    std::optional<SatelliteAtTransmission> satellite;
    if (c.primary && clock && s.exclusion != Exclusion::unsupported_system &&
        s.exclusion != Exclusion::no_signal && s.exclusion != Exclusion::no_ephemeris) {
      // The screening SPP evaluated it from the same pseudorange (its second clock refinement
      // moves the transmission time by dts * drift, far below a nanosecond).
      satellite = s.satellite ? s.satellite
                              : satellite_at_transmission(navigation_, s.sat, epoch.t,
                                                          c.primary->pseudorange_m, 1);
    }
    if (!satellite) {
      if (screened == Outcome::none) report.outcome.fill(Outcome::unavailable);
      out.satellites.push_back(report);
      continue;
    }
    c.clock = *clock;
    c.satellite = *satellite;
    c.look = rtk::azimuth_elevation(position, satellite->state.position_ecef);
    report.elevation_rad = c.look.elevation_rad;
    c.atmosphere =
        atmosphere_delays(klobuchar, epoch.t, position, c.look, spp_options_.atmosphere);
    if (screened == Outcome::none) {
      if (apply_mask(spp_options_.mask, s.code.cn0_dbhz, c.look.elevation_rad) !=
          MaskResult::pass) {
        report.outcome.fill(Outcome::masked);
      } else {
        c.usable = true;
      }
    }
    if (c.usable) {
      c.pseudorange =
          pseudorange_term(spp_options_, s.code, *satellite, c.look.elevation_rad, c.atmosphere);
      if (!c.pseudorange) {
        c.usable = false;
        report.outcome.fill(Outcome::unavailable);
      }
    }
    out.satellites.push_back(report);
    list.push_back(c);
  }
  return list;
}

void GnssFilter::seed_clocks(std::vector<Candidate>& list, FilterEpoch& out,
                             AnchorCross& anchor_cross) {
  const Eigen::Vector3d position = x_.segment<3>(kStatePosition);
  // A system seen for the first time: its clock from the median of its innovations with a
  // zero clock (robust to a minority of faulty satellites).
  for (int k = 0; k < kNumClockSystems; ++k) {
    if (clock_initialized_[static_cast<size_t>(k)]) continue;
    std::vector<double> values;
    for (const Candidate& c : list) {
      if (!c.usable || clock_index(c.clock) != k) continue;
      values.push_back(c.pseudorange->measured_m -
                       predict_pseudorange(*c.pseudorange, position, ClockBiases::Zero()));
    }
    if (values.empty()) continue;
    const int i = kStateClock + k;
    x_[i] = median(values);
    P_.row(i).setZero();
    P_.col(i).setZero();
    P_(i, i) = options_.initial_clock_sigma_m * options_.initial_clock_sigma_m;
    anchor_cross.row(i).setZero();
    clock_initialized_[static_cast<size_t>(k)] = true;
  }
  // A common step of every pseudorange: either a receiver clock jump (beyond 5 sigmas of the
  // predicted innovations: new common clock noise), or a clock the prediction knows only
  // loosely (no Doppler yet: the drift is unknown, and 30 s at 1 ppm is 9 km). Either way the
  // clocks are re-centred on the median innovation before any update: an innovation of
  // kilometres against a covariance that cancels to millimetres in the TDCP would cost the
  // update its precision.
  std::vector<double> innovations, variances;
  const ClockBiases clocks = x_.segment<kNumClockSystems>(kStateClock);
  for (const Candidate& c : list) {
    if (!c.usable) continue;
    const PseudorangeLinearization lin = linearize_pseudorange(*c.pseudorange, position, clocks);
    Eigen::Matrix<double, 1, kFilterStateSize> H = Eigen::Matrix<double, 1, kFilterStateSize>::Zero();
    H.segment<3>(kStatePosition) = lin.d_position;
    H.segment<kNumClockSystems>(kStateClock) = lin.d_clock;
    const Eigen::Matrix<double, kFilterStateSize, 1> Ph = P_ * H.transpose();
    innovations.push_back(lin.residual_m);
    variances.push_back(H.dot(Ph) + lin.variance_m2);
  }
  if (innovations.size() < 2) return;
  const double step = median(innovations);
  if (std::abs(step) <= options_.clock_jump_threshold_m) return;
  if (step * step <= 25.0 * median(variances)) {
    // Within the prediction: the conditional mean given the step, along the clock of the
    // system most satellites are in (the drift takes step / dt when it is what is unknown).
    // The covariance is left as it is: the updates below use these pseudoranges again.
    std::array<int, kNumClockSystems> per_system{};
    for (const Candidate& c : list) {
      if (c.usable) ++per_system[static_cast<size_t>(clock_index(c.clock))];
    }
    const int reference =
        kStateClock +
        static_cast<int>(std::max_element(per_system.begin(), per_system.end()) - per_system.begin());
    const FilterVector gain = P_.col(reference) / P_(reference, reference);
    x_ += gain * step;
    return;
  }
  x_.segment<kNumClockSystems>(kStateClock).array() += step;
  // A jump: new common clock error, independent of everything before.
  const double variance = options_.initial_clock_sigma_m * options_.initial_clock_sigma_m;
  P_.block<kNumClockSystems, kNumClockSystems>(kStateClock, kStateClock).array() += variance;
  out.clock_reset = true;
  char note[96];
  std::snprintf(note, sizeof(note), "receiver clock jump of %.1f m", step);
  out.note = note;
}

void GnssFilter::update_doppler(std::vector<Candidate>& list, const SppSolution& spp,
                                FilterEpoch& out, AnchorCross& anchor_cross) {
  const size_t type = type_index(MeasurementType::doppler);
  const Eigen::Vector3d position = x_.segment<3>(kStatePosition);
  const Eigen::Vector3d velocity = x_.segment<3>(kStateVelocity);
  Rows rows;
  for (size_t i = 0; i < list.size(); ++i) {
    Candidate& c = list[i];
    SatelliteOutcome& report = out.satellites[c.report];
    if (!c.usable || !std::isfinite(c.primary->doppler_hz)) {
      if (c.usable) report.outcome[type] = Outcome::none;
      continue;
    }
    if (!options_.use_doppler) {
      report.outcome[type] = Outcome::none;
      continue;
    }
    // Excluded by the Doppler RAIM of SPP (satellites SPP did not fit are not judged).
    if (spp.has_velocity && c.spp->exclusion == Exclusion::none && !c.spp->doppler_used) {
      report.outcome[type] = Outcome::raim;
      continue;
    }
    const double variance =
        measurement_variance(spp_options_.noise, Observable::doppler, c.spp->sat.system,
                             c.look.elevation_rad, c.primary->cn0_dbhz);
    const std::optional<DopplerTerm> term =
        make_doppler_term(*c.primary, c.satellite, variance, c.doppler_second);
    if (!term) {
      report.outcome[type] = Outcome::none;
      continue;
    }
    const DopplerLinearization lin =
        linearize_doppler(*term, position, velocity, x_[kStateDrift]);
    Eigen::Matrix<double, 1, kFilterStateSize> H = Eigen::Matrix<double, 1, kFilterStateSize>::Zero();
    H.segment<3>(kStateVelocity) = lin.d_velocity;
    H[kStateDrift] = lin.d_drift;
    rows.candidate.push_back(i);
    rows.H.push_back(H);
    rows.residual.push_back(lin.residual_mps);
    rows.variance.push_back(lin.variance_m2s2);
    report.innovation[type] = lin.residual_mps;
  }
  const RobustResult result =
      robust_update(rows, options_, gate_thresholds_, x_, P_, &anchor_cross, nullptr);
  for (size_t k = 0; k < rows.size(); ++k) {
    SatelliteOutcome& report = out.satellites[list[rows.candidate[k]].report];
    report.outcome[type] = result.applied ? result.outcome[k] : Outcome::gate;
    report.weight[type] = result.weight[k];
  }
}

void GnssFilter::update_tdcp(std::vector<Candidate>& list, const SlipReport& slips, double dt,
                             FilterEpoch& out, const AnchorCross& anchor_cross_in) {
  const size_t type = type_index(MeasurementType::tdcp);
  const Eigen::Vector3d position = x_.segment<3>(kStatePosition);
  const ClockBiases clocks = x_.segment<kNumClockSystems>(kStateClock);
  Rows rows;
  for (size_t i = 0; i < list.size(); ++i) {
    Candidate& c = list[i];
    SatelliteOutcome& report = out.satellites[c.report];
    if (!c.usable) continue;
    if (!options_.use_tdcp || !std::isfinite(c.primary->carrier_phase_cycles)) {
      report.outcome[type] = Outcome::none;
      continue;
    }
    const auto anchor = anchor_satellites_.find(c.spp->sat);
    const size_t k = static_cast<size_t>(clock_index(c.clock));
    if (!have_anchor_ || anchor == anchor_satellites_.end() ||
        anchor->second.observation.code != c.primary->code ||
        !slips.is_continuous(c.spp->sat, c.primary->code) || !anchor_clock_initialized_[k]) {
      report.outcome[type] = Outcome::slip;
      continue;
    }
    const AnchorSatellite& a = anchor->second;
    const double interval_sigma = options_.tdcp_rate_sigma_mps * dt;
    const double variance = 2.0 * measurement_variance(spp_options_.noise, Observable::phase,
                                                       c.spp->sat.system, c.look.elevation_rad,
                                                       c.primary->cn0_dbhz) +
                            interval_sigma * interval_sigma;
    std::optional<TdcpTerm> term =
        make_tdcp_term(a.observation, a.satellite, *c.primary, c.satellite, variance);
    if (!term) {
      report.outcome[type] = Outcome::none;
      continue;
    }
    // The phase carries +T - I: remove the models' change between the two epochs (at 30 s
    // intervals the troposphere of a low satellite changes by decimetres).
    const double iono_scale = rtk::iono_scale_from_l1(c.primary->frequency_hz);
    term->phase_difference_m -=
        (c.atmosphere.troposphere_m - a.atmosphere.troposphere_m) -
        iono_scale * (c.atmosphere.ionosphere_l1_m - a.atmosphere.ionosphere_l1_m);
    const TdcpLinearization lin = linearize_tdcp(*term, anchor_, position, clocks);
    Eigen::Matrix<double, 1, kFilterStateSize> H = Eigen::Matrix<double, 1, kFilterStateSize>::Zero();
    H.segment<3>(kStatePosition) = lin.d_position;
    H.segment<kNumClockSystems>(kStateClock) = lin.d_clock;
    // The anchor's error enters through the current line of sight, so that the TDCP
    // constrains the displacement only. Through the true one (the epoch-k line of sight) it
    // would also say something about the absolute position, with the change of the line of
    // sight between the epochs as lever (1e-4 per second): phase errors of a centimetre at 30 s
    // would move the solution by metres. That small difference is noise instead.
    Eigen::Matrix<double, 1, kAnchorSize> G;
    G.head<3>() = -lin.d_position;
    G.tail<kNumClockSystems>() = -lin.d_clock;
    const Eigen::RowVector3d lever =
        range_gradient(term->anchor_satellite_ecef, anchor_.antenna_ecef) - lin.d_position;
    const Eigen::Vector3d Pl = anchor_covariance_.topLeftCorner<3, 3>() * lever.transpose();
    rows.candidate.push_back(i);
    rows.H.push_back(H);
    rows.G.push_back(G);
    rows.residual.push_back(lin.residual_m);
    rows.variance.push_back(lin.variance_m2 + lever.dot(Pl));
    report.innovation[type] = lin.residual_m;
  }
  AnchorCross cross = anchor_cross_in;
  const RobustResult result =
      robust_update(rows, options_, gate_thresholds_, x_, P_, &cross, &anchor_covariance_);
  for (size_t k = 0; k < rows.size(); ++k) {
    SatelliteOutcome& report = out.satellites[list[rows.candidate[k]].report];
    report.outcome[type] = result.applied ? result.outcome[k] : Outcome::gate;
    report.weight[type] = result.weight[k];
  }
}

void GnssFilter::update_pseudorange(std::vector<Candidate>& list, double dt, FilterEpoch& out) {
  const size_t type = type_index(MeasurementType::pseudorange);
  const Eigen::Vector3d position = x_.segment<3>(kStatePosition);
  const ClockBiases clocks = x_.segment<kNumClockSystems>(kStateClock);
  const double inflation =
      dt > 0.0 ? std::max(1.0, options_.code_correlation_time_s / dt) : 1.0;
  Rows rows;
  rows.inflation = inflation;
  for (size_t i = 0; i < list.size(); ++i) {
    Candidate& c = list[i];
    SatelliteOutcome& report = out.satellites[c.report];
    if (!c.usable) continue;
    if (!options_.use_pseudorange) {
      report.outcome[type] = Outcome::none;
      continue;
    }
    if (!clock_initialized_[static_cast<size_t>(clock_index(c.clock))]) {
      report.outcome[type] = Outcome::unavailable;
      continue;
    }
    const PseudorangeLinearization lin = linearize_pseudorange(*c.pseudorange, position, clocks);
    Eigen::Matrix<double, 1, kFilterStateSize> H = Eigen::Matrix<double, 1, kFilterStateSize>::Zero();
    H.segment<3>(kStatePosition) = lin.d_position;
    H.segment<kNumClockSystems>(kStateClock) = lin.d_clock;
    rows.candidate.push_back(i);
    rows.H.push_back(H);
    rows.residual.push_back(lin.residual_m);
    rows.variance.push_back(lin.variance_m2);
    report.innovation[type] = lin.residual_m;
  }
  const RobustResult result =
      robust_update(rows, options_, gate_thresholds_, x_, P_, nullptr, nullptr);
  for (size_t k = 0; k < rows.size(); ++k) {
    SatelliteOutcome& report = out.satellites[list[rows.candidate[k]].report];
    report.outcome[type] = result.applied ? result.outcome[k] : Outcome::gate;
    report.weight[type] = result.weight[k];
  }
}

void GnssFilter::store_anchor(const std::vector<Candidate>& list) {
  have_anchor_ = true;
  anchor_.antenna_ecef = x_.segment<3>(kStatePosition);
  anchor_.clock_bias_m = x_.segment<kNumClockSystems>(kStateClock);
  anchor_covariance_ = anchor_block(P_);
  anchor_clock_initialized_ = clock_initialized_;
  anchor_satellites_.clear();
  for (const Candidate& c : list) {
    // Every satellite with a phase and an orbit: this epoch's screening does not decide
    // whether its phase can be differenced at the next.
    if (!c.primary || !std::isfinite(c.primary->carrier_phase_cycles)) continue;
    if (c.satellite.state.position_ecef.isZero()) continue;
    AnchorSatellite a;
    a.observation = *c.primary;
    a.satellite = c.satellite;
    // At the predicted position: the update moves it by far less than the models resolve.
    a.atmosphere = c.atmosphere;
    anchor_satellites_[c.spp->sat] = a;
  }
}

void GnssFilter::fill_output(FilterEpoch& out) const {
  out.position_ecef = x_.segment<3>(kStatePosition);
  out.velocity_ecef = x_.segment<3>(kStateVelocity);
  out.clock_bias_m = x_.segment<kNumClockSystems>(kStateClock);
  out.clock_estimated = clock_initialized_;
  out.clock_drift_mps = x_[kStateDrift];
  out.position_covariance = P_.block<3, 3>(kStatePosition, kStatePosition);
  out.velocity_covariance = P_.block<3, 3>(kStateVelocity, kStateVelocity);
}

namespace {

void count_outcomes(FilterEpoch& out) {
  out.counts = {};
  out.num_used = 0;
  out.used_per_system = {};
  for (const SatelliteOutcome& s : out.satellites) {
    for (size_t k = 0; k < 3; ++k) out.counts[k].add(s.outcome[k]);
    const Outcome code = s.of(MeasurementType::pseudorange);
    if (code == Outcome::used || code == Outcome::deweighted) {
      ++out.num_used;
      ++out.used_per_system[static_cast<size_t>(s.sat.system)];
    }
  }
}

// The SPP's own satellites and counts, for epochs the filter takes from it.
void outcomes_from_spp(const SppSolution& spp, FilterEpoch& out) {
  out.satellites.clear();
  for (const SppSatellite& s : spp.satellites) {
    SatelliteOutcome report;
    report.sat = s.sat;
    report.elevation_rad = s.elevation_rad;
    const Outcome o =
        s.exclusion == Exclusion::none ? Outcome::used : outcome_of_exclusion(s.exclusion);
    report.outcome[type_index(MeasurementType::pseudorange)] = o;
    report.weight[type_index(MeasurementType::pseudorange)] = o == Outcome::used ? 1.0 : 0.0;
    if (o == Outcome::used && spp.has_velocity) {
      report.outcome[type_index(MeasurementType::doppler)] =
          s.doppler_used ? Outcome::used : Outcome::raim;
    }
    out.satellites.push_back(report);
  }
  count_outcomes(out);
}

}  // namespace

FilterEpoch GnssFilter::process(const GnssEpoch& epoch) {
  FilterEpoch out;
  out.t = epoch.t;
  const double dt = initialized_ ? diff_seconds(epoch.t, t_) : 0.0;
  if (initialized_ && dt <= 0.0) {
    out.status = FilterStatus::skipped;
    out.note = "epoch not after the previous one";
    return out;
  }
  const SlipReport slips = slips_.update(epoch);
  std::optional<Eigen::Vector3d> guess;
  if (initialized_) {
    const Eigen::Vector3d p =
        x_.segment<3>(kStatePosition) + dt * x_.segment<3>(kStateVelocity);
    if (p.allFinite()) guess = p;
  }
  out.spp = solve_spp(epoch, navigation_, spp_options_, guess);
  const SppSolution& spp = out.spp;

  auto start_from_spp = [&](FilterStatus status, const std::string& note) {
    initialize(spp);
    std::vector<Candidate> list = candidates(epoch, spp, out);
    outcomes_from_spp(spp, out);
    store_anchor(list);
    fill_output(out);
    out.status = status;
    if (!note.empty()) out.note = note;
  };

  if (!initialized_) {
    if (!spp.valid()) {
      out.status = FilterStatus::no_solution;
      out.note = std::string("SPP: ") + to_string(spp.status);
      outcomes_from_spp(spp, out);
      have_anchor_ = false;
      return out;
    }
    const bool restart = ever_initialized_;
    ever_initialized_ = true;
    if (restart) ++reinitializations_;
    start_from_spp(restart ? FilterStatus::reinitialized : FilterStatus::initialized,
                   restart ? "restarted from SPP after an outage" : "");
    return out;
  }

  // A long outage: the prediction is worthless; restart from SPP or drop the solution.
  if (dt > options_.max_prediction_s) {
    char note[96];
    std::snprintf(note, sizeof(note), "gap of %.1f s", dt);
    if (spp.valid()) {
      ++reinitializations_;
      start_from_spp(FilterStatus::reinitialized, std::string(note) + ": restarted from SPP");
    } else {
      initialized_ = false;
      have_anchor_ = false;
      out.status = FilterStatus::no_solution;
      out.note = note;
      outcomes_from_spp(spp, out);
    }
    return out;
  }

  AnchorCross anchor_cross;
  predict(dt, anchor_cross);
  t_ = epoch.t;
  std::vector<Candidate> list = candidates(epoch, spp, out);
  seed_clocks(list, out, anchor_cross);
  update_doppler(list, spp, out, anchor_cross);
  update_tdcp(list, slips, dt, out, anchor_cross);
  update_pseudorange(list, dt, out);
  count_outcomes(out);

  // Divergence monitoring. Only the filter's own pseudoranges judge it: an SPP that
  // disagrees is as likely the one misled (NLOS on a third of the sky passes RAIM as often
  // as not), and restarting from it would import the fault.
  const MeasurementCounts& code = out.count(MeasurementType::pseudorange);
  const int available = code.accepted() + code.gate + code.robust;
  const bool bad =
      available >= 4 && (code.accepted() < 4 ||
                         code.gate + code.robust > options_.max_rejected_fraction * available);
  bad_epochs_ = bad ? bad_epochs_ + 1 : 0;
  if (code.accepted() > 0) last_pseudorange_update_ = epoch.t;

  if (bad_epochs_ >= options_.max_bad_epochs && spp.valid()) {
    char note[128];
    std::snprintf(note, sizeof(note),
                  "%d consecutive epochs with most pseudoranges rejected: restarted from SPP",
                  bad_epochs_);
    ++reinitializations_;
    start_from_spp(FilterStatus::reinitialized, note);
    return out;
  }
  if (diff_seconds(epoch.t, last_pseudorange_update_) > options_.max_prediction_s) {
    initialized_ = false;
    have_anchor_ = false;
    out.status = FilterStatus::no_solution;
    out.note = "no pseudorange update for longer than max_prediction_s";
    return out;
  }
  const bool any = code.accepted() + out.count(MeasurementType::doppler).accepted() +
                       out.count(MeasurementType::tdcp).accepted() >
                   0;
  out.status = any ? FilterStatus::updated : FilterStatus::predicted;
  store_anchor(list);
  fill_output(out);
  return out;
}

}  // namespace livgo::gnss
