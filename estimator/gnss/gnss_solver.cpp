#include "estimator/gnss/gnss_solver.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace livgo::gnss {

namespace {

Eigen::Matrix3d enu_rotation(const geo::Geodetic& llh) {
  return geo::rotation_enu_from_ecef(llh.latitude_deg, llh.longitude_deg);
}

void set_position(GnssSolution& s, const Eigen::Vector3d& ecef, const Eigen::Matrix3d& covariance) {
  s.position_ecef = ecef;
  s.llh = geo::ecef_to_geodetic(ecef);
  const Eigen::Matrix3d R = enu_rotation(s.llh);
  const Eigen::Matrix3d enu = R * covariance * R.transpose();
  s.position_std_enu = enu.diagonal().cwiseMax(0.0).cwiseSqrt();
}

void set_velocity(GnssSolution& s, const Eigen::Vector3d& ecef) {
  s.has_velocity = true;
  s.velocity_ecef = ecef;
  s.velocity_enu = enu_rotation(s.llh) * ecef;
}

void add_exclusions(ExclusionCounts& total, const ExclusionCounts& e) {
  total.unsupported_system += e.unsupported_system;
  total.no_signal += e.no_signal;
  total.no_ephemeris += e.no_ephemeris;
  total.unhealthy += e.unhealthy;
  total.low_cn0 += e.low_cn0;
  total.low_elevation += e.low_elevation;
  total.raim += e.raim;
  total.doppler_raim += e.doppler_raim;
}

}  // namespace

const char* to_string(SolveMode mode) { return mode == SolveMode::spp ? "spp" : "filter"; }

void GnssSolverOptions::bind(ConfigSection& s) {
  s.field("mode", mode,
          EnumNames<SolveMode>{{"spp", SolveMode::spp}, {"filter", SolveMode::filter}},
          "spp: per-epoch least squares; filter: EKF over position, velocity and clocks");
  s.field("iono_free", iono_free,
          EnumNames<IonoFreeChoice>{{"auto", IonoFreeChoice::automatic},
                                    {"on", IonoFreeChoice::on},
                                    {"off", IonoFreeChoice::off}},
          "iono-free pseudoranges: auto = when civil signals are tracked on a second frequency");
  s.section("spp", spp);
  s.section("filter", filter);
  s.section("levelled_ionosphere", levelled_ionosphere);
}

GnssSolution solution_from_spp(const SppSolution& spp) {
  GnssSolution s;
  s.t = spp.t;
  s.mode = SolveMode::spp;
  s.valid = spp.valid();
  s.status = to_string(spp.status);
  s.spp_exclusions = spp.exclusions;
  const ExclusionCounts& e = spp.exclusions;
  MeasurementCounts& code = s.counts[static_cast<size_t>(MeasurementType::pseudorange)];
  code.masked = e.low_cn0 + e.low_elevation + e.unhealthy;
  code.raim = e.raim;
  code.unavailable = e.unsupported_system + e.no_signal + e.no_ephemeris;
  s.num_rejected = code.rejected();
  if (!s.valid) {
    s.note = std::string("SPP: ") + s.status;
    return s;
  }
  code.used = spp.num_used;
  s.num_used = spp.num_used;
  s.used_per_system = spp.used_per_system;
  set_position(s, spp.position_ecef, spp.position_covariance);
  s.clock_bias_m = spp.clock_bias_m;
  s.clock_estimated = spp.clock_estimated;
  if (spp.has_velocity) {
    set_velocity(s, spp.velocity_ecef);
    s.clock_drift_mps = spp.clock_drift_mps;
    MeasurementCounts& doppler = s.counts[static_cast<size_t>(MeasurementType::doppler)];
    for (const SppSatellite& sat : spp.satellites) doppler.used += sat.doppler_used ? 1 : 0;
    doppler.raim = e.doppler_raim;
  }
  return s;
}

GnssSolution solution_from_filter(const FilterEpoch& epoch) {
  GnssSolution s;
  s.t = epoch.t;
  s.mode = SolveMode::filter;
  s.valid = epoch.valid();
  s.status = to_string(epoch.status);
  s.note = epoch.note;
  s.spp_exclusions = epoch.spp.exclusions;
  s.counts = epoch.counts;
  for (const SatelliteOutcome& sat : epoch.satellites) {
    const Outcome o = sat.of(MeasurementType::pseudorange);
    if (o == Outcome::masked || o == Outcome::raim || o == Outcome::gate || o == Outcome::robust) {
      ++s.num_rejected;
    }
  }
  if (!s.valid) return s;
  s.num_used = epoch.num_used;
  s.used_per_system = epoch.used_per_system;
  set_position(s, epoch.position_ecef, epoch.position_covariance);
  set_velocity(s, epoch.velocity_ecef);
  s.clock_bias_m = epoch.clock_bias_m;
  s.clock_estimated = epoch.clock_estimated;
  s.clock_drift_mps = epoch.clock_drift_mps;
  return s;
}

namespace {

// A civil signal on a band other than the first: code letters of the semi-codeless P(Y)
// tracking (W, P, Y, also M and N, military) do not count.
bool civil_second_frequency(const GnssObservation& o) {
  const char band = o.code[0], attribute = o.code[1];
  switch (o.sat.system) {
    case GnssSystem::gps:
    case GnssSystem::qzss:
      return (band == '2' && (attribute == 'S' || attribute == 'L' || attribute == 'X')) ||
             band == '5';
    case GnssSystem::glonass:
      return band == '2' && attribute == 'C';
    case GnssSystem::galileo:
      return band == '5' || band == '7' || band == '8' || band == '6';
    case GnssSystem::beidou:
      return band == '7' || band == '6' || band == '5';
    default:
      return false;
  }
}

}  // namespace

bool tracks_civil_second_frequency(const std::vector<GnssEpoch>& epochs, size_t epochs_to_look) {
  std::set<SatelliteId> seen, civil;
  for (size_t i = 0; i < epochs.size() && i < epochs_to_look; ++i) {
    for (const GnssObservation& o : epochs[i].observations) {
      if (!std::isfinite(o.pseudorange_m)) continue;
      seen.insert(o.sat);
      if (civil_second_frequency(o)) civil.insert(o.sat);
    }
  }
  return !seen.empty() && 2 * civil.size() >= seen.size();
}

GnssSolveResult solve_gnss(const rtk::ObservationFile& observations,
                           const rtk::Navigation& navigation, const GnssSolverOptions& options,
                           Progress* progress, const CancelToken* cancel) {
  GnssSolveResult result;
  GnssSolveSummary& summary = result.summary;
  const size_t n = observations.epochs.size();
  result.solutions.reserve(n);
  if (progress) progress->begin_stage("gnss solve", 0.0, 1.0);
  // The choice decides; spp.iono_free (the SPP's own switch, shared with the fusion) only
  // forces it on under `auto`.
  SppOptions spp_options = options.spp;
  spp_options.iono_free =
      options.iono_free == IonoFreeChoice::on ||
      (options.iono_free == IonoFreeChoice::automatic &&
       (options.spp.iono_free || tracks_civil_second_frequency(observations.epochs)));
  summary.iono_free = spp_options.iono_free;
  GnssFilter filter(navigation, spp_options, options.filter);
  IonosphereLeveller leveller(options.levelled_ionosphere, spp_options);
  if (options.levelled_ionosphere.enable && options.levelled_ionosphere.batch) {
    // The whole file is at hand: a first pass for each arc's level over its whole length.
    IonosphereLeveller first(options.levelled_ionosphere, spp_options);
    for (const GnssEpoch& e : observations.epochs) first.observe(e, navigation);
    leveller.use_final_levels(first.final_levels());
  }
  std::map<std::string, int> failures;  // epochs without a solution, by status
  GnssEpoch levelled;  // a copy that carries the levelled ionosphere, its storage reused
  for (size_t i = 0; i < n; ++i) {
    if (cancel) cancel->throw_if_cancelled();
    if (options.levelled_ionosphere.enable) {
      levelled = observations.epochs[i];
      leveller.annotate(levelled, navigation);
    }
    const GnssEpoch& epoch = options.levelled_ionosphere.enable ? levelled : observations.epochs[i];
    GnssSolution solution;
    if (options.mode == SolveMode::spp) {
      solution = solution_from_spp(solve_spp(epoch, navigation, spp_options));
    } else {
      const FilterEpoch e = filter.process(epoch);
      solution = solution_from_filter(e);
      if (e.clock_reset) ++summary.clock_resets;
      // The SPP status says why the filter could not start (or restart).
      if (!e.valid()) ++failures[e.spp.valid() ? solution.status : to_string(e.spp.status)];
    }
    if (options.mode == SolveMode::spp && !solution.valid) ++failures[solution.status];
    ++summary.epochs;
    summary.solutions += solution.valid ? 1 : 0;
    add_exclusions(summary.spp_exclusions, solution.spp_exclusions);
    for (size_t k = 0; k < 3; ++k) summary.counts[k].add(solution.counts[k]);
    result.solutions.push_back(std::move(solution));
    if (progress) progress->report(static_cast<double>(i + 1) / static_cast<double>(n));
  }
  summary.reinitializations = filter.reinitializations();

  // Diagnoses a user can act on.
  const ExclusionCounts& e = summary.spp_exclusions;
  const int seen = e.no_ephemeris + e.unhealthy + e.low_cn0 + e.low_elevation + e.raim +
                   e.no_signal + e.unsupported_system +
                   summary.counts[static_cast<size_t>(MeasurementType::pseudorange)].accepted();
  if (n > 0 && summary.solutions == 0 && e.no_ephemeris > 0 && e.no_ephemeris * 2 >= seen) {
    summary.messages.push_back(
        "no broadcast ephemeris matches the observations (" +
        observations.epochs.front().t.to_iso_gpst() + " to " +
        observations.epochs.back().t.to_iso_gpst() +
        " GPST): the navigation file is for another time or other satellites");
  }
  if (summary.epochs > summary.solutions) {
    std::string text = std::to_string(summary.epochs - summary.solutions) + " of " +
                       std::to_string(summary.epochs) + " epochs without a solution:";
    for (const auto& [status, count] : failures) {
      text += " " + status + " " + std::to_string(count);
    }
    summary.messages.push_back(text);
  }
  if (options.levelled_ionosphere.enable && !summary.iono_free) {
    summary.levelled_arcs = leveller.arcs_levelled();
    if (summary.levelled_arcs == 0) {
      std::ostringstream text;
      text << "levelled ionosphere: no satellite arc reached "
           << options.levelled_ionosphere.min_epochs
           << " epochs with code and phase on two frequencies (a gap over "
           << options.levelled_ionosphere.max_gap_s
           << " s restarts an arc): the broadcast ionosphere was used";
      summary.messages.push_back(text.str());
    }
  }
  if (progress) progress->finish();
  return result;
}

}  // namespace livgo::gnss
