// `livgo gnss solve --obs F --nav F [--nav F ...] [--mode spp|filter] -o solution.csv`: a
// GNSS-only trajectory from a RINEX observation file and broadcast ephemerides
// (estimator/gnss/gnss_solver.hpp). Options: `-c FILE` (a YAML file with a `gnss_solve`
// section), `--set gnss_solve.KEY=VALUE`, `--iono-free`, `--single-frequency`,
// `--levelled-ionosphere`, `--format csv|tum`, `--print-config`.
//
// solution.csv: a header line, then one row per observation epoch, in this column order:
//   week           GPS week of the epoch's receiver time tag (GPST)
//   tow_s          seconds into that week
//   ecef_x_m, ecef_y_m, ecef_z_m    antenna position, WGS84 ECEF, m
//   lat_deg, lon_deg, h_m           the same, geodetic (ellipsoidal height)
//   vel_e_mps, vel_n_mps, vel_u_mps antenna velocity, local east/north/up, m/s
//   nsat_used      satellites whose pseudorange is in the solution
//   nsat_rejected  satellites screened out: C/N0 or elevation mask, health, RAIM, the
//                  filter's chi-square gate or robust step (not: unsupported systems, no
//                  signal, no ephemeris)
//   mode           spp or filter
//   gps_s          the time tag as seconds since the GPS epoch 1980-01-06 (GPST)
//   std_e_m, std_n_m, std_u_m       position standard deviations, local east/north/up, m
//   status         spp: ok, too_few_satellites, not_converged, raim_failed, bad_geometry;
//                  filter: initialized, updated, predicted, reinitialized, no_solution, skipped
// An epoch without a position keeps its row with the position, velocity and std fields empty,
// so availability can be counted. Velocity fields are empty where SPP had no Doppler.
//
// --format tum: `t x y z qx qy qz qw` per epoch with a position, t in GPS seconds, x y z in the
// ENU frame at the first fix (declared by the `# livgo enu origin: LAT LON H` line), identity
// orientation (GNSS alone gives none).
//
// The file appears only complete: it is written next to the target under a temporary name and
// renamed into place, so a failure leaves nothing half-written.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/progress.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/gnss_solver.hpp"
#include "ingest/rinex_line_check.hpp"

namespace livgo::cli {

namespace {

namespace fs = std::filesystem;

struct SolveArgs {
  std::string obs_file;
  std::vector<std::string> nav_files;
  std::string mode;  // empty: the configuration's (filter by default)
  std::string output;
  std::string format = "csv";
  std::string config_file;
  std::vector<std::string> overrides;
  bool iono_free = false;
  bool single_frequency = false;
  bool levelled_ionosphere = false;
  bool print_config = false;
};

// A file that takes its name only when complete.
class StagedFile {
 public:
  explicit StagedFile(const std::string& path) : final_(path) {
    if (final_.empty()) throw Error("output file: empty path");
    const fs::path target(final_);
    if (fs::is_directory(target)) throw Error(final_ + ": is a folder");
    const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
    staging_ = (parent / ("." + target.filename().string() + ".partial-" +
                          std::to_string(::getpid())))
                   .string();
    file_ = std::fopen(staging_.c_str(), "w");
    if (!file_) throw Error(final_ + ": cannot write");
  }
  ~StagedFile() {
    if (file_) std::fclose(file_);
    if (!committed_) {
      std::error_code ec;
      fs::remove(staging_, ec);
    }
  }
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  std::FILE* get() { return file_; }
  void commit() {
    const bool failed = std::ferror(file_) != 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed || !closed) throw Error(final_ + ": write failed");
    std::error_code ec;
    fs::rename(staging_, final_, ec);
    if (ec) throw Error(final_ + ": cannot move the result into place: " + ec.message());
    committed_ = true;
  }

 private:
  std::string final_;
  std::string staging_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Seconds as written from integer nanoseconds, so that no time tag is rounded.
std::string seconds_text(int64_t ns) {
  const bool negative = ns < 0;
  const uint64_t magnitude = negative ? static_cast<uint64_t>(-ns) : static_cast<uint64_t>(ns);
  char text[48];
  const uint64_t per_second = 1000000000;
  std::snprintf(text, sizeof(text), "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "",
                magnitude / per_second, magnitude % per_second);
  std::string out(text);
  // Trailing zeros say nothing; keep milliseconds.
  while (out.size() > 1 && out.back() == '0' && out.size() - out.find('.') > 4) out.pop_back();
  return out;
}

void write_csv(std::FILE* f, const std::vector<gnss::GnssSolution>& solutions) {
  std::fprintf(f,
               "week,tow_s,ecef_x_m,ecef_y_m,ecef_z_m,lat_deg,lon_deg,h_m,vel_e_mps,vel_n_mps,"
               "vel_u_mps,nsat_used,nsat_rejected,mode,gps_s,std_e_m,std_n_m,std_u_m,status\n");
  for (const gnss::GnssSolution& s : solutions) {
    const WeekTow wt = s.t.to_week_tow();
    const int64_t tow_ns = s.t.ns() - static_cast<int64_t>(wt.week) * Time::kNsPerWeek;
    std::fprintf(f, "%d,%s,", wt.week, seconds_text(tow_ns).c_str());
    if (s.valid) {
      std::fprintf(f, "%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,", s.position_ecef.x(), s.position_ecef.y(),
                   s.position_ecef.z(), s.llh.latitude_deg, s.llh.longitude_deg, s.llh.height_m);
    } else {
      std::fprintf(f, ",,,,,,");
    }
    if (s.valid && s.has_velocity) {
      std::fprintf(f, "%.4f,%.4f,%.4f,", s.velocity_enu.x(), s.velocity_enu.y(),
                   s.velocity_enu.z());
    } else {
      std::fprintf(f, ",,,");
    }
    std::fprintf(f, "%d,%d,%s,%s,", s.num_used, s.num_rejected, gnss::to_string(s.mode),
                 seconds_text(s.t.ns()).c_str());
    if (s.valid) {
      std::fprintf(f, "%.4f,%.4f,%.4f,", s.position_std_enu.x(), s.position_std_enu.y(),
                   s.position_std_enu.z());
    } else {
      std::fprintf(f, ",,,");
    }
    std::fprintf(f, "%s\n", s.status.c_str());
  }
}

void write_tum(std::FILE* f, const std::vector<gnss::GnssSolution>& solutions) {
  std::optional<geo::EnuFrame> enu;
  for (const gnss::GnssSolution& s : solutions) {
    if (!s.valid) continue;
    if (!enu) {
      enu.emplace(s.llh);
      std::fprintf(f, "# livgo enu origin: %.9f %.9f %.4f\n", s.llh.latitude_deg,
                   s.llh.longitude_deg, s.llh.height_m);
      std::fprintf(f,
                   "# time (GPS seconds since 1980-01-06) x y z qx qy qz qw: GNSS antenna in ENU "
                   "(orientation not estimated)\n");
    }
    const Eigen::Vector3d p = enu->from_ecef(s.position_ecef);
    std::fprintf(f, "%s %.9f %.9f %.9f 0 0 0 1\n", seconds_text(s.t.ns()).c_str(), p.x(), p.y(),
                 p.z());
  }
}

gnss::GnssSolverOptions load_options(const SolveArgs& args) {
  Config config = args.config_file.empty() ? Config() : Config::load_file(args.config_file);
  for (const std::string& assignment : args.overrides) config.apply_override(assignment);
  gnss::GnssSolverOptions options = config.get<gnss::GnssSolverOptions>("gnss_solve");
  // A misspelt section would otherwise be ignored silently.
  config.check_all_sections_read();
  if (!args.mode.empty())
    options.mode = args.mode == "spp" ? gnss::SolveMode::spp : gnss::SolveMode::filter;
  if (args.iono_free) options.iono_free = gnss::IonoFreeChoice::on;
  if (args.single_frequency) options.iono_free = gnss::IonoFreeChoice::off;
  if (args.levelled_ionosphere) {
    options.levelled_ionosphere.enable = true;
    options.iono_free = gnss::IonoFreeChoice::off;  // the correction is for single-frequency codes
  }
  return options;
}

void print_summary(const std::string& path, const gnss::GnssSolveResult& result,
                   gnss::SolveMode mode) {
  const gnss::GnssSolveSummary& s = result.summary;
  const auto& code = s.counts[static_cast<size_t>(gnss::MeasurementType::pseudorange)];
  const auto& doppler = s.counts[static_cast<size_t>(gnss::MeasurementType::doppler)];
  const auto& tdcp = s.counts[static_cast<size_t>(gnss::MeasurementType::tdcp)];
  std::printf("%s: %d epochs, %d with a position (%s, %s pseudoranges%s)", path.c_str(),
              s.epochs, s.solutions, gnss::to_string(mode),
              s.iono_free ? "iono-free" : "single-frequency",
              s.levelled_arcs >= 0
                  ? (", ionosphere levelled over " + std::to_string(s.levelled_arcs) + " arcs").c_str()
                  : "");
  if (mode == gnss::SolveMode::filter) {
    std::printf(", %d re-initialisations, %d receiver clock jumps", s.reinitializations,
                s.clock_resets);
  }
  std::printf("\n  pseudoranges: %d used (%d deweighted); rejected: mask %d, RAIM %d", code.accepted(),
              code.deweighted, code.masked, code.raim);
  if (mode == gnss::SolveMode::filter) {
    std::printf(", gate %d, robust %d", code.gate, code.robust);
    std::printf("\n  Doppler: %d used, %d rejected; TDCP: %d used, %d rejected, %d without a "
                "slip-free track",
                doppler.accepted(), doppler.raim + doppler.gate + doppler.robust, tdcp.accepted(),
                tdcp.gate + tdcp.robust, tdcp.slip);
  }
  std::printf("\n");
}

}  // namespace

void register_gnss_solve_command(CLI::App& app) {
  CLI::App* gnss = nullptr;
  try {
    gnss = app.get_subcommand("gnss");
  } catch (const CLI::OptionNotFound&) {
    gnss = app.add_subcommand("gnss", "GNSS tools: summaries of observation files, GNSS-only "
                                      "solutions");
    gnss->require_subcommand(1);
  }
  auto args = std::make_shared<SolveArgs>();
  auto* cmd = gnss->add_subcommand(
      "solve", "GNSS-only trajectory from RINEX: per-epoch SPP or the EKF (filter)");
  cmd->add_option("--obs", args->obs_file, "RINEX observation file");
  cmd->add_option("--nav", args->nav_files, "RINEX navigation file(s) (repeatable)");
  cmd->add_option("--mode", args->mode, "spp or filter (default: filter, or the config's)")
      ->check(CLI::IsMember({"spp", "filter"}));
  cmd->add_option("-o,--output", args->output, "solution file (replaced if it exists)");
  cmd->add_option("--format", args->format, "csv (default) or tum")
      ->check(CLI::IsMember({"csv", "tum"}));
  cmd->add_option("-c,--config", args->config_file, "YAML file with a gnss_solve section");
  cmd->add_option("--set", args->overrides, "override: gnss_solve.KEY=VALUE (repeatable)")
      ->type_name("KEY=VALUE");
  cmd->add_flag("--iono-free", args->iono_free,
                "iono-free code wherever two frequencies are tracked (gnss_solve.iono_free=on; "
                "default auto: when civil second-frequency signals are tracked)");
  cmd->add_flag("--single-frequency", args->single_frequency,
                "first-frequency code with the broadcast ionosphere (gnss_solve.iono_free=off)")
      ->excludes("--iono-free");
  cmd->add_flag("--levelled-ionosphere", args->levelled_ionosphere,
                "single-frequency code, its ionosphere levelled by a second frequency's carrier "
                "(gnss_solve.levelled_ionosphere.enable=true, gnss_solve.iono_free=off)")
      ->excludes("--iono-free");
  cmd->add_flag("--print-config", args->print_config,
                "print the effective gnss_solve configuration and exit");
  cmd->callback([args] {
    gnss::GnssSolverOptions options = load_options(*args);
    if (args->print_config) {
      ConfigWriter writer;
      writer.add("gnss_solve", options);
      std::cout << writer.yaml();
      return;
    }
    if (args->obs_file.empty()) throw CLI::ValidationError("gnss solve", "give --obs FILE");
    if (args->nav_files.empty()) throw CLI::ValidationError("gnss solve", "give --nav FILE");
    if (args->output.empty()) throw CLI::ValidationError("gnss solve", "give -o FILE");

    const rtk::Navigation nav = rtk::read_rinex_nav(args->nav_files);
    rtk::ObservationFile obs = rtk::read_rinex_obs(args->obs_file, &nav);
    // Observations on damaged lines are dropped, not solved with half-read values.
    const ingest::DamagedLines damaged = ingest::drop_damaged_observations(args->obs_file, obs.epochs);
    if (!damaged.message.empty()) spdlog::warn("{}", damaged.message);
    // Opened before the work, so an unwritable target fails fast.
    StagedFile out(args->output);
    int last_decile = -1;
    Progress progress([&](double f, std::string_view stage) {
      const int decile = static_cast<int>(f * 10);
      if (decile != last_decile) spdlog::info("{:3d}% {}", decile * 10, stage);
      last_decile = decile;
    });
    const gnss::GnssSolveResult result = gnss::solve_gnss(obs, nav, options, &progress);
    for (const std::string& message : result.summary.messages) spdlog::warn("{}", message);
    if (args->format == "tum") {
      write_tum(out.get(), result.solutions);
    } else {
      write_csv(out.get(), result.solutions);
    }
    out.commit();
    print_summary(args->output, result, options.mode);
  });
}

}  // namespace livgo::cli
