#include "estimator/gnss/spp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/rtklib/navigation.hpp"

namespace livgo::gnss {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
// Below this distance from the earth's centre the look angles and atmosphere are meaningless
// (the first iterations from the centre): no elevation mask, zenith weights, no atmosphere.
constexpr double kNearSurfaceRadiusM = 6.0e6;

bool system_enabled(const std::vector<std::string>& systems, GnssSystem system) {
  const char letter = system_letter(system);
  return std::any_of(systems.begin(), systems.end(),
                     [letter](const std::string& s) { return s.size() == 1 && s[0] == letter; });
}

bool usable_code(const GnssObservation& o, const SppOptions& options) {
  return std::isfinite(o.pseudorange_m) && o.pseudorange_m >= options.min_pseudorange_m &&
         o.pseudorange_m <= options.max_pseudorange_m;
}

// A satellite that passed selection, ephemeris, health and C/N0: what every fit uses.
struct Candidate {
  size_t report;  // index into SppSolution::satellites
  CodeMeasurement code;
  SatelliteAtTransmission satellite;
  ClockSystem clock = ClockSystem::gps;
  const GnssObservation* primary = nullptr;  // its Doppler feeds the velocity fit
  const GnssObservation* doppler_second = nullptr;  // with it, iono-free (doppler_iono_free)
};

struct Context {
  Time t;
  rtk::KlobucharParameters klobuchar;
  const SppOptions& options;
};

struct Row {
  size_t candidate = 0;
  double residual = 0.0;
  double variance = 1.0;
  Eigen::RowVector3d gradient = Eigen::RowVector3d::Zero();  // d h / d (position or velocity)
  ClockSystem clock = ClockSystem::gps;
  rtk::AzEl look;
};

// Unknowns: three, then one clock column per ClockSystem present in the rows (position fit),
// or a single drift column (velocity fit).
struct Columns {
  std::array<int, kNumClockSystems> of_clock{{-1, -1, -1, -1}};
  int count = 3;
};

Columns clock_columns(const std::vector<Row>& rows) {
  Columns c;
  for (const Row& row : rows) {
    int& column = c.of_clock[static_cast<size_t>(clock_index(row.clock))];
    if (column < 0) column = c.count++;
  }
  return c;
}

Eigen::MatrixXd position_design(const std::vector<Row>& rows, const Columns& columns) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), columns.count);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    H.block<1, 3>(r, 0) = rows[i].gradient;
    H(r, columns.of_clock[static_cast<size_t>(clock_index(rows[i].clock))]) = 1.0;
  }
  return H;
}

Eigen::MatrixXd velocity_design(const std::vector<Row>& rows) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Ones(static_cast<Eigen::Index>(rows.size()), 4);
  for (size_t i = 0; i < rows.size(); ++i) {
    H.block<1, 3>(static_cast<Eigen::Index>(i), 0) = rows[i].gradient;
  }
  return H;
}

void split_rows(const std::vector<Row>& rows, Eigen::VectorXd& residual,
                Eigen::VectorXd& variance) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  residual.resize(n);
  variance.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    residual[i] = rows[static_cast<size_t>(i)].residual;
    variance[i] = rows[static_cast<size_t>(i)].variance;
  }
}

// Weighted normal equations N dx = b; false when N is singular.
bool solve_normal(const Eigen::MatrixXd& H, const Eigen::VectorXd& residual,
                  const Eigen::VectorXd& variance, Eigen::VectorXd& dx,
                  Eigen::MatrixXd& covariance) {
  const Eigen::VectorXd weight = variance.cwiseInverse();
  const Eigen::MatrixXd N = H.transpose() * weight.asDiagonal() * H;
  const Eigen::VectorXd b = H.transpose() * weight.asDiagonal() * residual;
  const Eigen::LLT<Eigen::MatrixXd> llt(N);
  if (llt.info() != Eigen::Success) return false;
  dx = llt.solve(b);
  covariance = llt.solve(Eigen::MatrixXd::Identity(N.rows(), N.cols()));
  return dx.allFinite() && covariance.allFinite();
}

double weighted_ssr(const Eigen::VectorXd& residual, const Eigen::VectorXd& variance) {
  return residual.cwiseAbs2().cwiseQuotient(variance).sum();
}

// Pseudorange rows of the active candidates at one linearisation point; candidates below the
// elevation mask go to `masked`.
std::vector<Row> pseudorange_rows(const std::vector<Candidate>& candidates,
                                  const std::vector<bool>& active, const Eigen::Vector3d& position,
                                  const ClockBiases& clock, const Context& ctx,
                                  std::vector<size_t>* masked) {
  const bool near_surface = position.norm() > kNearSurfaceRadiusM;
  const double mask_rad = ctx.options.mask.min_elevation_deg * kDegToRad;
  std::vector<Row> rows;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!active[i]) continue;
    const Candidate& c = candidates[i];
    const std::optional<LineOfSight> los = line_of_sight(c.satellite.state.position_ecef, position);
    if (!los) continue;
    const rtk::AzEl look = near_surface ? los->look : rtk::AzEl{0.0, kPi / 2.0};
    if (near_surface && look.elevation_rad < mask_rad) {
      if (masked) masked->push_back(i);
      continue;
    }
    const AtmosphereDelays atmosphere =
        near_surface
            ? atmosphere_delays(ctx.klobuchar, ctx.t, position, look, ctx.options.atmosphere)
            : AtmosphereDelays{};
    const std::optional<PseudorangeTerm> term =
        pseudorange_term(ctx.options, c.code, c.satellite, look.elevation_rad, atmosphere);
    if (!term) continue;
    const PseudorangeLinearization lin = linearize_pseudorange(*term, position, clock);
    Row row;
    row.candidate = i;
    row.residual = lin.residual_m;
    row.variance = lin.variance_m2;
    row.gradient = lin.d_position;
    row.clock = c.clock;
    row.look = look;
    rows.push_back(row);
  }
  return rows;
}

struct PositionFit {
  bool converged = false;
  bool singular = false;
  int iterations = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  ClockBiases clock = ClockBiases::Zero();
  std::vector<Row> rows;       // at the solution
  std::vector<size_t> masked;  // below the elevation mask at the solution
  Columns columns;
  Eigen::MatrixXd covariance;  // of the unknowns
};

PositionFit fit_position(const std::vector<Candidate>& candidates, const std::vector<bool>& active,
                         const Eigen::Vector3d& position, const ClockBiases& clock,
                         const Context& ctx) {
  PositionFit fit;
  fit.position = position;
  fit.clock = clock;
  for (int iteration = 1; iteration <= ctx.options.max_iterations; ++iteration) {
    fit.masked.clear();
    fit.rows = pseudorange_rows(candidates, active, fit.position, fit.clock, ctx, &fit.masked);
    fit.columns = clock_columns(fit.rows);
    if (static_cast<int>(fit.rows.size()) < fit.columns.count) return fit;
    Eigen::VectorXd residual, variance, dx;
    split_rows(fit.rows, residual, variance);
    const Eigen::MatrixXd H = position_design(fit.rows, fit.columns);
    if (!solve_normal(H, residual, variance, dx, fit.covariance)) {
      fit.singular = true;
      return fit;
    }
    fit.position += dx.head<3>();
    for (int k = 0; k < kNumClockSystems; ++k) {
      const int column = fit.columns.of_clock[static_cast<size_t>(k)];
      if (column >= 0) fit.clock[k] += dx[column];
    }
    fit.iterations = iteration;
    if (dx.norm() < ctx.options.convergence_m) {
      fit.converged = true;
      break;
    }
  }
  if (!fit.converged) return fit;
  // Residuals, masks and covariance at the solution itself (the last step was below the
  // convergence limit, but the set may still change by a satellite at the mask).
  fit.masked.clear();
  fit.rows = pseudorange_rows(candidates, active, fit.position, fit.clock, ctx, &fit.masked);
  fit.columns = clock_columns(fit.rows);
  if (static_cast<int>(fit.rows.size()) < fit.columns.count) {
    fit.converged = false;
    return fit;
  }
  Eigen::VectorXd residual, variance, dx;
  split_rows(fit.rows, residual, variance);
  if (!solve_normal(position_design(fit.rows, fit.columns), residual, variance, dx,
                    fit.covariance)) {
    fit.singular = true;
    fit.converged = false;
  }
  return fit;
}

// Removed clock columns: excluding the only satellite of a system also removes its unknown.
int redundancy_after_exclusion(const std::vector<Row>& rows, const Columns& columns, size_t k) {
  const ClockSystem clock = rows[k].clock;
  const bool alone = std::count_if(rows.begin(), rows.end(),
                                   [clock](const Row& r) { return r.clock == clock; }) == 1;
  return static_cast<int>(rows.size()) - 1 - (columns.count - (alone ? 1 : 0));
}

GateResult residual_test(const Eigen::VectorXd& residual, const Eigen::VectorXd& variance,
                         int unknowns, double probability) {
  GateResult test;
  test.dof = static_cast<int>(residual.size()) - unknowns;
  test.statistic = weighted_ssr(residual, variance);
  test.threshold = test.dof >= 1 ? chi_square_quantile(probability, test.dof) : 0.0;
  // Without redundancy there is nothing to test: accepted, as pntpos's valsol does.
  test.passed = test.dof < 1 || test.statistic < test.threshold;
  return test;
}

size_t largest(const Eigen::VectorXd& values) {
  Eigen::Index k = 0;
  values.maxCoeff(&k);
  return static_cast<size_t>(k);
}

std::vector<Row> doppler_rows(const std::vector<Candidate>& candidates,
                              const std::vector<size_t>& used, const Eigen::Vector3d& position,
                              const Eigen::Vector3d& velocity, double drift, const Context& ctx) {
  std::vector<Row> rows;
  for (size_t i : used) {
    const Candidate& c = candidates[i];
    const rtk::AzEl look = rtk::azimuth_elevation(position, c.satellite.state.position_ecef);
    const double variance =
        measurement_variance(ctx.options.noise, Observable::doppler, c.code.sat.system,
                             look.elevation_rad, c.primary->cn0_dbhz);
    const std::optional<DopplerTerm> term =
        make_doppler_term(*c.primary, c.satellite, variance, c.doppler_second);
    if (!term) continue;
    const DopplerLinearization lin = linearize_doppler(*term, position, velocity, drift);
    Row row;
    row.candidate = i;
    row.residual = lin.residual_mps;
    row.variance = lin.variance_m2s2;
    row.gradient = lin.d_velocity;
    row.clock = c.clock;
    row.look = look;
    rows.push_back(row);
  }
  return rows;
}

// Velocity and drift by weighted least squares with the same exclusion as the position.
void solve_velocity(const std::vector<Candidate>& candidates, std::vector<size_t> used,
                    const Context& ctx, SppSolution& solution) {
  const SppOptions& o = ctx.options;
  int excluded = 0;
  for (;;) {
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    double drift = 0.0;
    std::vector<Row> rows;
    Eigen::MatrixXd covariance;
    // The model is linear in (v, drift): the second pass only confirms the first.
    for (int pass = 0; pass < 2; ++pass) {
      rows = doppler_rows(candidates, used, solution.position_ecef, velocity, drift, ctx);
      if (rows.size() < 4) return;
      Eigen::VectorXd residual, variance, dx;
      split_rows(rows, residual, variance);
      if (!solve_normal(velocity_design(rows), residual, variance, dx, covariance)) return;
      velocity += dx.head<3>();
      drift += dx[3];
    }
    rows = doppler_rows(candidates, used, solution.position_ecef, velocity, drift, ctx);
    Eigen::VectorXd residual, variance;
    split_rows(rows, residual, variance);
    const GateResult test = residual_test(residual, variance, 4, o.raim_probability);
    if (!o.raim || test.passed) {
      solution.has_velocity = true;
      solution.velocity_ecef = velocity;
      solution.clock_drift_mps = drift;
      solution.velocity_covariance = covariance.topLeftCorner<3, 3>();
      solution.velocity_test = test;
      for (const Row& row : rows) {
        SppSatellite& s = solution.satellites[candidates[row.candidate].report];
        s.doppler_used = true;
        s.doppler_residual_mps = row.residual;
      }
      return;
    }
    if (excluded >= o.max_exclusions || static_cast<int>(rows.size()) - 5 < o.min_redundancy) {
      solution.velocity_test = test;
      return;
    }
    const size_t k = largest(normalized_residuals(velocity_design(rows), residual, variance));
    used.erase(std::find(used.begin(), used.end(), rows[k].candidate));
    ++excluded;
    ++solution.exclusions.doppler_raim;
  }
}

}  // namespace

std::vector<SignalId> parse_signals(const std::vector<std::string>& list, const char* key) {
  std::vector<SignalId> out;
  for (const std::string& text : list) {
    const std::optional<GnssSystem> system =
        text.size() == 3 ? system_from_letter(text[0]) : std::nullopt;
    if (!system) throw Error(std::string(key) + ": not a signal like G1C: " + text);
    out.push_back(SignalId{*system, {{text[1], text[2]}}});
  }
  return out;
}

const GnssObservation* pick_signal(const std::vector<const GnssObservation*>& observations,
                                   const std::vector<SignalId>& priority, const SppOptions& options,
                                   const GnssObservation* skip) {
  for (const SignalId& signal : priority) {
    for (const GnssObservation* o : observations) {
      if (o != skip && o->sat.system == signal.system && o->code == signal.code &&
          usable_code(*o, options)) {
        return o;
      }
    }
  }
  return nullptr;
}

const GnssObservation* second_signal(const GnssEpoch& epoch, const GnssObservation& primary,
                                     const std::vector<SignalId>& priority,
                                     const SppOptions& options) {
  std::vector<const GnssObservation*> of_satellite;
  for (const GnssObservation& o : epoch.observations) {
    if (o.sat == primary.sat) of_satellite.push_back(&o);
  }
  return pick_signal(of_satellite, priority, options, &primary);
}

// ---- options and names ----

void SppOptions::bind(ConfigSection& s) {
  s.field("systems", systems, "RINEX letters of the systems used (G R E C J)");
  s.field("signals", signals, "code signals in order of preference, e.g. G1C");
  s.field("iono_free", iono_free, "iono-free combination where a second signal exists");
  s.field("second_signals", second_signals, "second signal of the iono-free pair, by preference");
  s.field("doppler_iono_free", doppler_iono_free,
          "velocity from the iono-free Doppler of the code signal and a second signal");
  s.field("min_pseudorange_m", min_pseudorange_m, "shorter pseudoranges are not used, m");
  s.field("max_pseudorange_m", max_pseudorange_m, "longer pseudoranges are not used, m");
  s.section("mask", mask);
  s.section("atmosphere", atmosphere);
  s.section("noise", noise);
  s.field("code_bias_sigma_m", code_bias_sigma_m, "sigma of the broadcast group delay, m");
  s.field("iono_error_fraction", iono_error_fraction, "sigma of Klobuchar as a fraction of it");
  s.field("tropo_error_zenith_m", tropo_error_zenith_m, "sigma of Saastamoinen at the zenith, m");
  s.field("max_ephemeris_variance_m2", max_ephemeris_variance_m2,
          "satellites with a larger orbit/clock variance are unhealthy, m^2");
  s.field("max_iterations", max_iterations, "Gauss-Newton iterations");
  s.field("convergence_m", convergence_m, "Gauss-Newton step below this: converged, m");
  s.field("raim", raim, "exclude satellites while the residuals fail the chi-square test");
  s.field("raim_probability", raim_probability, "chi-square probability of the RAIM test");
  s.field("min_redundancy", min_redundancy, "measurements minus unknowns left after exclusion");
  s.field("max_exclusions", max_exclusions, "most satellites RAIM may exclude");
  s.field("max_gdop", max_gdop, "solutions with a larger GDOP are rejected");
  s.field("velocity", velocity, "velocity and clock drift from Doppler");
}

const char* to_string(SppStatus status) {
  switch (status) {
    case SppStatus::ok:
      return "ok";
    case SppStatus::too_few_satellites:
      return "too_few_satellites";
    case SppStatus::not_converged:
      return "not_converged";
    case SppStatus::raim_failed:
      return "raim_failed";
    case SppStatus::bad_geometry:
      return "bad_geometry";
  }
  return "?";
}

const char* to_string(Exclusion exclusion) {
  switch (exclusion) {
    case Exclusion::none:
      return "none";
    case Exclusion::unsupported_system:
      return "unsupported_system";
    case Exclusion::no_signal:
      return "no_signal";
    case Exclusion::no_ephemeris:
      return "no_ephemeris";
    case Exclusion::unhealthy:
      return "unhealthy";
    case Exclusion::low_cn0:
      return "low_cn0";
    case Exclusion::low_elevation:
      return "low_elevation";
    case Exclusion::raim:
      return "raim";
  }
  return "?";
}

void ExclusionCounts::add(Exclusion exclusion) {
  switch (exclusion) {
    case Exclusion::none:
      break;
    case Exclusion::unsupported_system:
      ++unsupported_system;
      break;
    case Exclusion::no_signal:
      ++no_signal;
      break;
    case Exclusion::no_ephemeris:
      ++no_ephemeris;
      break;
    case Exclusion::unhealthy:
      ++unhealthy;
      break;
    case Exclusion::low_cn0:
      ++low_cn0;
      break;
    case Exclusion::low_elevation:
      ++low_elevation;
      break;
    case Exclusion::raim:
      ++raim;
      break;
  }
}

SppSatellite::SppSatellite()
    : residual_m(kNaN), variance_m2(kNaN), normalized_residual(kNaN), doppler_residual_mps(kNaN) {}

Dop::Dop() : gdop(kNaN), pdop(kNaN), hdop(kNaN), vdop(kNaN) {}

const SppSatellite* SppSolution::find(SatelliteId sat) const {
  for (const SppSatellite& s : satellites) {
    if (s.sat == sat) return &s;
  }
  return nullptr;
}

// ---- least-squares helpers ----

Eigen::VectorXd normalized_residuals(const Eigen::MatrixXd& H, const Eigen::VectorXd& residual,
                                     const Eigen::VectorXd& variance) {
  const Eigen::VectorXd weight = variance.cwiseInverse();
  const Eigen::MatrixXd N = H.transpose() * weight.asDiagonal() * H;
  const Eigen::MatrixXd N_inv = N.ldlt().solve(Eigen::MatrixXd::Identity(N.rows(), N.cols()));
  Eigen::VectorXd out(residual.size());
  for (Eigen::Index i = 0; i < residual.size(); ++i) {
    const Eigen::RowVectorXd h = H.row(i);
    const double q = variance[i] - h.dot(N_inv * h.transpose());
    // q ~ 0: the measurement alone determines an unknown (its residual is zero anyway).
    out[i] = std::abs(residual[i]) / std::sqrt(std::max(q, 1e-12 * variance[i]));
  }
  return out;
}

Dop dilution_of_precision(const std::vector<rtk::AzEl>& looks,
                          const std::vector<ClockSystem>& clocks) {
  std::vector<Row> rows(looks.size());
  for (size_t i = 0; i < looks.size(); ++i) {
    const double ce = std::cos(looks[i].elevation_rad);
    rows[i].gradient =
        -Eigen::RowVector3d(std::sin(looks[i].azimuth_rad) * ce,
                            std::cos(looks[i].azimuth_rad) * ce, std::sin(looks[i].elevation_rad));
    rows[i].clock = clocks[i];
  }
  Dop dop;
  const Columns columns = clock_columns(rows);
  if (static_cast<int>(rows.size()) < columns.count) return dop;
  const Eigen::MatrixXd G = position_design(rows, columns);
  const Eigen::LLT<Eigen::MatrixXd> llt(G.transpose() * G);
  if (llt.info() != Eigen::Success) return dop;
  const Eigen::MatrixXd Q = llt.solve(Eigen::MatrixXd::Identity(columns.count, columns.count));
  dop.gdop = std::sqrt(Q.trace());
  dop.pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
  dop.hdop = std::sqrt(Q(0, 0) + Q(1, 1));
  dop.vdop = std::sqrt(Q(2, 2));
  return dop;
}

// ---- the solver ----

SppSolution solve_spp(const GnssEpoch& epoch, const rtk::Navigation& navigation,
                      const SppOptions& options,
                      const std::optional<Eigen::Vector3d>& initial_position) {
  const std::vector<SignalId> primary_signals = parse_signals(options.signals, "spp.signals");
  const std::vector<SignalId> second_signals =
      parse_signals(options.second_signals, "spp.second_signals");
  const Context ctx{epoch.t, rtk::klobuchar_parameters(navigation), options};

  SppSolution solution;
  solution.t = epoch.t;
  std::map<SatelliteId, std::vector<const GnssObservation*>> by_satellite;
  for (const GnssObservation& o : epoch.observations) by_satellite[o.sat].push_back(&o);

  // Selection, ephemeris, health and C/N0: everything that needs no receiver position.
  std::vector<Candidate> candidates;
  for (const auto& [sat, observations] : by_satellite) {
    SppSatellite report;
    report.sat = sat;
    const std::optional<ClockSystem> clock = clock_system_of(sat.system);
    const GnssObservation* first = pick_signal(observations, primary_signals, options);
    // The iono-free pair's second signal, for the code (iono_free) and the Doppler.
    const GnssObservation* second =
        first && (options.iono_free || options.doppler_iono_free)
            ? pick_signal(observations, second_signals, options, first)
            : nullptr;
    std::optional<CodeMeasurement> code;
    if (first && options.iono_free && second) code = iono_free_code(*first, *second, navigation);
    if (first && !code) code = code_measurement(*first, navigation);
    std::optional<SatelliteAtTransmission> satellite;
    if (!clock || !system_enabled(options.systems, sat.system)) {
      report.exclusion = Exclusion::unsupported_system;
    } else if (!code) {
      report.exclusion = Exclusion::no_signal;
    } else {
      report.code = *code;
      satellite = satellite_at_transmission(navigation, sat, epoch.t, first->pseudorange_m);
      report.satellite = satellite;
      if (!satellite) {
        report.exclusion = Exclusion::no_ephemeris;
      } else if (!satellite->state.healthy() ||
                 satellite->state.variance_m2 > options.max_ephemeris_variance_m2) {
        report.exclusion = Exclusion::unhealthy;
      } else if (apply_mask(options.mask, code->cn0_dbhz, kPi / 2.0) == MaskResult::low_cn0) {
        report.exclusion = Exclusion::low_cn0;
      }
    }
    if (report.exclusion == Exclusion::none) {
      candidates.push_back(Candidate{solution.satellites.size(), *code, *satellite, *clock, first,
                                     options.doppler_iono_free ? second : nullptr});
    }
    solution.satellites.push_back(report);
  }

  // Gauss-Newton and RAIM.
  std::vector<bool> active(candidates.size(), true);
  Eigen::Vector3d position = initial_position.value_or(Eigen::Vector3d::Zero());
  ClockBiases clock = ClockBiases::Zero();
  PositionFit fit;
  for (;;) {
    fit = fit_position(candidates, active, position, clock, ctx);
    if (!fit.converged) {
      const bool few = static_cast<int>(fit.rows.size()) < fit.columns.count;
      solution.status = few            ? SppStatus::too_few_satellites
                        : fit.singular ? SppStatus::bad_geometry
                                       : SppStatus::not_converged;
      break;
    }
    Eigen::VectorXd residual, variance;
    split_rows(fit.rows, residual, variance);
    solution.raim_test =
        residual_test(residual, variance, fit.columns.count, options.raim_probability);
    if (!options.raim || solution.raim_test.passed) {
      solution.status = SppStatus::ok;
      break;
    }
    const Eigen::VectorXd w =
        normalized_residuals(position_design(fit.rows, fit.columns), residual, variance);
    const size_t k = largest(w);
    if (static_cast<int>(solution.raim_excluded.size()) >= options.max_exclusions ||
        redundancy_after_exclusion(fit.rows, fit.columns, k) < options.min_redundancy) {
      solution.status = SppStatus::raim_failed;
      break;
    }
    const size_t c = fit.rows[k].candidate;
    active[c] = false;
    solution.satellites[candidates[c].report].exclusion = Exclusion::raim;
    solution.raim_excluded.push_back(candidates[c].code.sat);
    position = fit.position;
    clock = fit.clock;
  }

  // Report the last fit, valid or not, so a caller can see what failed.
  solution.position_ecef = fit.position;
  solution.iterations = fit.iterations;
  for (int k = 0; k < kNumClockSystems; ++k) {
    const int column = fit.columns.of_clock[static_cast<size_t>(k)];
    solution.clock_estimated[static_cast<size_t>(k)] = column >= 0;
    solution.clock_bias_m[k] = column >= 0 ? fit.clock[k] : 0.0;
  }
  if (fit.converged) solution.position_covariance = fit.covariance.topLeftCorner<3, 3>();
  for (size_t i : fit.masked) {
    solution.satellites[candidates[i].report].exclusion = Exclusion::low_elevation;
  }
  if (fit.converged) {
    // Active but in no row: geodist rejected the satellite position (inside the earth).
    std::vector<bool> accounted(candidates.size(), false);
    for (const Row& row : fit.rows) accounted[row.candidate] = true;
    for (size_t i : fit.masked) accounted[i] = true;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (active[i] && !accounted[i]) {
        solution.satellites[candidates[i].report].exclusion = Exclusion::unhealthy;
      }
    }
  }
  std::vector<rtk::AzEl> looks;
  std::vector<ClockSystem> clocks;
  std::vector<size_t> used;
  Eigen::VectorXd w;
  if (fit.converged) {
    Eigen::VectorXd residual, variance;
    split_rows(fit.rows, residual, variance);
    w = normalized_residuals(position_design(fit.rows, fit.columns), residual, variance);
  }
  for (size_t r = 0; r < fit.rows.size(); ++r) {
    const Row& row = fit.rows[r];
    const Candidate& c = candidates[row.candidate];
    SppSatellite& s = solution.satellites[c.report];
    s.residual_m = row.residual;
    s.variance_m2 = row.variance;
    if (w.size() == static_cast<Eigen::Index>(fit.rows.size())) {
      s.normalized_residual = w[static_cast<Eigen::Index>(r)];
    }
    looks.push_back(row.look);
    clocks.push_back(row.clock);
    used.push_back(row.candidate);
    ++solution.used_per_system[static_cast<size_t>(c.code.sat.system)];
  }
  solution.num_used = static_cast<int>(fit.rows.size());
  // Look angles at the final position for every candidate, used or not.
  if (fit.position.norm() > kNearSurfaceRadiusM) {
    for (const Candidate& c : candidates) {
      const rtk::AzEl look = rtk::azimuth_elevation(fit.position, c.satellite.state.position_ecef);
      solution.satellites[c.report].azimuth_rad = look.azimuth_rad;
      solution.satellites[c.report].elevation_rad = look.elevation_rad;
    }
  }
  solution.dop = dilution_of_precision(looks, clocks);
  if (solution.status == SppStatus::ok && !(solution.dop.gdop <= options.max_gdop)) {
    solution.status = SppStatus::bad_geometry;
  }
  for (const SppSatellite& s : solution.satellites) solution.exclusions.add(s.exclusion);

  if (solution.valid() && options.velocity) solve_velocity(candidates, used, ctx, solution);
  return solution;
}

std::optional<PseudorangeTerm> pseudorange_term(const SppOptions& options,
                                                const CodeMeasurement& code,
                                                const SatelliteAtTransmission& satellite,
                                                double elevation_rad,
                                                const AtmosphereDelays& atmosphere) {
  const IonosphereCorrection iono =
      ionosphere_correction(code, atmosphere, options.iono_error_fraction);
  AtmosphereDelays corrected = atmosphere;
  corrected.ionosphere_l1_m = iono.delay_l1_m;
  // RTKLIB varerr + the pntpos extras: noise model, ephemeris (URA), group delay, and the
  // ionosphere's and Saastamoinen's model errors.
  const double measurement = measurement_variance(options.noise, Observable::code,
                                                  code.sat.system, elevation_rad, code.cn0_dbhz) *
                             code.noise_factor * code.noise_factor;
  const double iono_sigma = code.iono_scale * iono.sigma_l1_m;
  const double tropo = options.tropo_error_zenith_m / (std::sin(elevation_rad) + 0.1);
  const double variance =
      measurement + satellite.state.variance_m2 +
      options.code_bias_sigma_m * options.code_bias_sigma_m + iono_sigma * iono_sigma +
      (options.atmosphere.troposphere ? tropo * tropo : 0.0);
  return make_pseudorange_term(code, satellite, corrected, variance);
}

}  // namespace livgo::gnss
