// `livgo eval suite`: simulate, run every configuration, evaluate, tabulate, plot.
#include "eval/suite.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/geodesy/enu_frame.hpp"
#include "eval/association.hpp"
#include "eval/metrics.hpp"
#include "eval/report.hpp"
#include "eval/suite_runs.hpp"
#include "sim/simulation.hpp"

namespace livgo::eval {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRnx2rtkp = "/usr/bin/rnx2rtkp";

// Runs argv[0] (an absolute path) with `argv` in `cwd` (empty: this process's), stdout and
// stderr into `log_path` (opened before changing folder), stdin from /dev/null; no shell.
// Returns the exit status (128 + signal when killed, -1 when it could not start).
int run_program(const std::vector<std::string>& argv, const std::string& cwd,
                const std::string& log_path) {
  std::vector<char*> cargv;
  cargv.reserve(argv.size() + 1);
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0) _exit(126);
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
    dup2(in, 0);
    dup2(out, 1);
    dup2(out, 2);
    execv(cargv[0], cargv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

bool is_executable(const std::string& path) { return access(path.c_str(), X_OK) == 0; }

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write");
  out << text;
  out.flush();
  if (!out) throw Error(path.string() + ": write failed");
}

// Epoch lines of a RINEX 3 observation file ("> yyyy mm dd ...").
size_t count_rinex3_epochs(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read");
  size_t n = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '>') ++n;
  }
  return n;
}

// ---- configuration: rtklib_spp --------------------------------------------------------------

RunOutput run_rtklib_spp(const RunContext& ctx) {
  if (!is_executable(kRnx2rtkp)) {
    throw SkipRun(std::string(kRnx2rtkp) + " not found (Debian package rtklib)");
  }
  const fs::path work(ctx.work_dir);
  // The options go through a conf file: rnx2rtkp's -sys parser is broken. navsys bits:
  // GPS 1 + GLONASS 4 + Galileo 8 + BeiDou 32 = 45.
  write_text(work / "rnx2rtkp.conf",
             "pos1-posmode       =single\n"
             "pos1-frequency     =l1\n"
             "pos1-elmask        =10\n"
             "pos1-ionoopt       =brdc\n"
             "pos1-tropopt       =saas\n"
             "pos1-navsys        =45\n"
             "out-solformat      =xyz\n"
             "out-timeform       =tow\n"
             "out-timesys        =gpst\n");
  // Only names the suite made, relative to the run folder: DIR/<scenario>/<config>.
  const std::vector<std::string> argv{kRnx2rtkp, "-k", "rnx2rtkp.conf", "-e",
                                      "-o",      "rnx2rtkp.pos", "../log/gnss.obs",
                                      "../log/gnss.nav"};
  const int rc = run_program(argv, ctx.work_dir, (work / "rnx2rtkp.log").string());
  if (rc != 0) {
    throw Error("rnx2rtkp exited with status " + std::to_string(rc) + " (see " +
                (work / "rnx2rtkp.log").string() + ")");
  }
  const Trajectory gt = read_tum((fs::path(ctx.log_dir) / "groundtruth.tum").string());
  if (!gt.enu_origin) throw InputError(ctx.log_dir + "/groundtruth.tum", "no ENU origin line");
  RunOutput out;
  out.estimate = read_rtklib_ecef_pos((work / "rnx2rtkp.pos").string(), *gt.enu_origin);
  out.point = EstimatePoint::antenna;
  out.position_only = true;
  out.epochs_expected = count_rinex3_epochs((fs::path(ctx.log_dir) / "gnss.obs").string());
  out.notes.push_back("rnx2rtkp SPP (L1, broadcast iono, Saastamoinen, 10 deg mask, GREC)");
  return out;
}

// ---- helpers for the table ------------------------------------------------------------------

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string utc_now_iso() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string machine_description() {
  std::string cpu;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) cpu = line.substr(colon + 2);
      break;
    }
  }
  utsname u{};
  std::string host = uname(&u) == 0 ? std::string(u.sysname) + " " + u.release + " " + u.machine
                                    : std::string("unknown system");
  std::ostringstream s;
  s << std::thread::hardware_concurrency() << " cores";
  if (!cpu.empty()) s << " of " << cpu;
  s << ", " << host;
  return s.str();
}

std::string find_plot_script() {
  std::vector<fs::path> roots;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path dir = exe.parent_path();
    for (int i = 0; i < 5 && !dir.empty(); ++i) {
      roots.push_back(dir);
      if (dir == dir.parent_path()) break;
      dir = dir.parent_path();
    }
  }
  roots.push_back(fs::current_path(ec));
  for (const auto& root : roots) {
    const fs::path candidate = root / "scripts" / "plot_run.py";
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  return {};
}

const SuiteConfiguration& find_configuration(const std::string& name) {
  for (const auto& c : suite_configurations()) {
    if (c.name == name) return c;
  }
  std::string known;
  for (const auto& c : suite_configurations()) known += (known.empty() ? "" : ", ") + c.name;
  throw Error("unknown configuration '" + name + "' (known: " + known + ")");
}

void write_errors_csv(const fs::path& path, const Trajectory& reference, const Trajectory& est,
                      double start_gpst_s) {
  const MatchedPoses m = associate(reference.poses, est.poses, AssociationOptions{});
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write");
  out << "t_s,dE_m,dN_m,dU_m\n" << std::fixed << std::setprecision(4);
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d d = m.est[i].translation() - m.gt[i].translation();
    out << m.times[i].seconds() - start_gpst_s << "," << d.x() << "," << d.y() << "," << d.z()
        << "\n";
  }
  if (!out) throw Error(path.string() + ": write failed");
}

void write_modes_csv(const fs::path& path, const std::vector<ModeInterval>& modes) {
  std::ostringstream s;
  s << "start_s,end_s,mode\n";
  for (const auto& m : modes) s << m.start_s << "," << m.end_s << "," << m.mode << "\n";
  write_text(path, s.str());
}

// Evaluates `out` against the log's truth, writes the run's files; fills `r`.
void evaluate_run(const RunOutput& out, const LogTruth& truth, const fs::path& work,
                  const fs::path& log_dir, RunResult& r) {
  const Trajectory reference = out.point == EstimatePoint::antenna
                                   ? move_to_lever_arm(truth.gt, truth.lever_arm)
                                   : truth.gt;
  write_tum((work / "estimate.tum").string(), out.estimate);
  write_tum((work / "reference.tum").string(), reference);
  EvalOptions none;
  none.align = AlignMode::none;
  EvalOptions se3;
  se3.align = AlignMode::se3;
  const EvalResult abs = evaluate(reference, out.estimate, none);
  const EvalResult ate = evaluate(reference, out.estimate, se3);
  r.local_frame = out.local_frame;
  r.enu_horizontal_rmse_m = abs.enu_unaligned.horizontal_rmse_m;
  r.enu_vertical_rmse_m = abs.enu_unaligned.vertical_rmse_m;
  r.enu_rmse_3d_m = abs.enu_unaligned.rmse_3d_m;
  r.ate_rmse_m = ate.ate_translation_m.rmse;
  if (!out.position_only) r.ate_rotation_rmse_deg = ate.ate_rotation_deg.rmse;
  r.matched = abs.matched;
  r.point = out.point;
  const size_t expected = out.epochs_expected ? out.epochs_expected : out.estimate.poses.size();
  r.coverage = expected ? std::min(1.0, static_cast<double>(out.estimate.poses.size()) /
                                            static_cast<double>(expected))
                        : 0.0;

  const ReportInputs inputs{(work / "reference.tum").string(), (work / "estimate.tum").string()};
  nlohmann::json doc;
  doc["scenario"] = r.scenario;
  doc["configuration"] = r.configuration;
  doc["log"] = log_dir.string();
  doc["compared_point"] = out.point == EstimatePoint::antenna ? "antenna" : "imu";
  doc["lever_arm_m"] = {truth.lever_arm.x(), truth.lever_arm.y(), truth.lever_arm.z()};
  doc["position_only"] = out.position_only;
  doc["epochs_expected"] = expected;
  doc["epochs_solved"] = out.estimate.poses.size();
  doc["coverage"] = r.coverage;
  if (out.local_frame) {
    doc["enu_rmse_m"] = "not applicable (estimate in its own local frame)";
  } else {
    doc["enu_rmse_m"] = {{"horizontal", r.enu_horizontal_rmse_m},
                         {"vertical", r.enu_vertical_rmse_m},
                         {"3d", r.enu_rmse_3d_m}};
  }
  r.figures = out.figures;
  for (const auto& [name, value] : out.figures) doc["figures"][name] = value;
  doc["ate_se3_rmse_m"] = r.ate_rmse_m;
  doc["ate_se3_rotation_rmse_deg"] =
      r.ate_rotation_rmse_deg ? nlohmann::json(*r.ate_rotation_rmse_deg) : nlohmann::json();
  doc["notes"] = out.notes;
  doc["align_none"] = to_json(abs, inputs);
  doc["align_se3"] = to_json(ate, inputs);
  if (out.position_only) {
    doc["align_se3"]["ate"]["rotation_deg"] = "not applicable (position-only estimate)";
    doc["align_none"]["ate"]["rotation_deg"] = "not applicable (position-only estimate)";
  }
  write_text(work / "eval.json", doc.dump(2) + "\n");
  write_errors_csv(work / "errors.csv", reference, out.estimate, truth.start_gpst_s);
  if (!out.modes.empty()) write_modes_csv(work / "modes.csv", out.modes);
}

std::string cell_text(const RunResult& r) {
  switch (r.status) {
    case RunStatus::ok:
      return (r.local_frame ? std::string("n/a") : fixed(r.enu_rmse_3d_m, 2)) + " / " +
             fixed(r.ate_rmse_m, 2);
    case RunStatus::skipped:
      return "skipped";
    case RunStatus::failed:
      return "failed";
    case RunStatus::pending:
      return "pending";
  }
  return "";
}

}  // namespace

LogTruth read_log_truth(const std::string& log_dir) {
  LogTruth t;
  t.gt = read_tum((fs::path(log_dir) / "groundtruth.tum").string());
  const std::string yaml_path = (fs::path(log_dir) / "scenario.yaml").string();
  try {
    const YAML::Node root = YAML::LoadFile(yaml_path);
    const YAML::Node truth = root["truth"];
    const YAML::Node arm = truth["lever_arm"];
    if (!arm || !arm.IsSequence() || arm.size() != 3) {
      throw InputError(yaml_path, "truth.lever_arm: expected a list of 3 numbers");
    }
    t.lever_arm = Eigen::Vector3d(arm[0].as<double>(), arm[1].as<double>(), arm[2].as<double>());
    t.start_gpst_s = truth["start_gpst_s"].as<double>();
    t.gnss_time_offset_s = truth["gnss_time_offset_s"].as<double>();
    for (const auto& e : root["timeline"]) {
      t.timeline.push_back(
          {e["event"].as<std::string>(), e["start_s"].as<double>(), e["end_s"].as<double>()});
    }
  } catch (const YAML::Exception& e) {
    throw InputError(yaml_path, e.what());
  }
  return t;
}

bool LogTruth::during(const std::string& event, double t_s) const {
  for (const auto& e : timeline) {
    if (e.event == event && t_s >= e.start_s && t_s <= e.end_s) return true;
  }
  return false;
}

// ---- registry -------------------------------------------------------------------------------

const std::vector<SuiteConfiguration>& suite_configurations() {
  static const std::vector<SuiteConfiguration> registry{
      {"rtklib_spp",
       "GNSS only: RTKLIB rnx2rtkp single-point positioning (antenna positions)",
       run_rtklib_spp},
      {"lio", "LiDAR-inertial odometry, no GNSS (livgo map, gnss.enable=false)", run_lio},
      {"lio_gnss_norej", "LIO + tightly coupled GNSS, no outlier rejection (gnss.rejection=none)",
       [](const RunContext& c) { return run_lio_gnss(c, fusion::Rejection::none); }},
      {"lio_gnss_full", "FAST-LIVGO: LIO + GNSS with dual-mode rejection (gnss.rejection=dual)",
       [](const RunContext& c) { return run_lio_gnss(c, fusion::Rejection::dual); }},
      {"gnss_filter", "livgo's GNSS-only filter (livgo gnss solve --mode filter)", run_gnss_filter},
  };
  return registry;
}

std::vector<std::string> suite_scenarios() { return {"campus", "urban", "uav", "open"}; }

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::ok:
      return "ok";
    case RunStatus::skipped:
      return "skipped";
    case RunStatus::failed:
      return "failed";
    case RunStatus::pending:
      return "pending";
  }
  return "?";
}

Trajectory move_to_lever_arm(const Trajectory& imu_truth, const Eigen::Vector3d& lever_arm) {
  Trajectory out = imu_truth;
  for (auto& p : out.poses) p.position = p.position + p.orientation * lever_arm;
  return out;
}

Trajectory read_rtklib_ecef_pos(const std::string& path, const geo::Geodetic& origin) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read");
  const geo::EnuFrame enu(origin);
  Trajectory t;
  t.enu_origin = origin;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '%') continue;
    std::istringstream fields(line);
    int week = 0;
    double tow = 0.0;
    Eigen::Vector3d ecef;
    if (!(fields >> week >> tow >> ecef.x() >> ecef.y() >> ecef.z()) || !ecef.allFinite()) {
      throw InputError(path + ":" + std::to_string(line_no),
                       "expected 'week tow x y z ...' (rnx2rtkp -e, out-timeform=tow)");
    }
    StampedPose p;
    // Round to the microsecond: rnx2rtkp prints the time to the millisecond.
    const Time raw = Time::from_week_tow(week, tow);
    p.time = Time::from_ns((raw.ns() + 500) / 1000 * 1000);
    p.position = enu.from_ecef(ecef);
    if (!t.poses.empty() && !(t.poses.back().time < p.time)) continue;  // duplicate epoch
    t.poses.push_back(p);
  }
  if (t.poses.empty()) throw InputError(path, "no solution (rnx2rtkp solved no epoch)");
  return t;
}

SuiteResult run_suite(const SuiteOptions& options, Progress& progress, const CancelToken& cancel) {
  const auto wall_start = std::chrono::steady_clock::now();
  // Validate everything before the first (long) simulation.
  if (options.output_dir.empty()) throw Error("eval suite: no output folder");
  if (options.scenarios.empty()) throw Error("eval suite: no scenario");
  const auto known = suite_scenarios();
  for (const auto& s : options.scenarios) {
    if (std::find(known.begin(), known.end(), s) == known.end()) {
      throw Error("unknown scenario '" + s + "' (known: campus, urban, uav, open)");
    }
  }
  std::vector<const SuiteConfiguration*> configs;
  if (options.configurations.empty()) {
    for (const auto& c : suite_configurations()) configs.push_back(&c);
  } else {
    for (const auto& name : options.configurations) configs.push_back(&find_configuration(name));
  }
  if (options.duration_s && !(*options.duration_s > 0.0)) {
    throw Error("eval suite: --duration must be positive");
  }
  std::error_code ec;
  const fs::path dir = fs::absolute(options.output_dir, ec);
  if (ec) throw Error(options.output_dir + ": " + ec.message());
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !options.replace_existing) {
      throw Error(dir.string() + ": exists and is not empty (use --force to replace)");
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create (" + ec.message() + ")");

  SuiteResult result;
  std::string plot_script;
  bool plots = options.plots;
  if (plots) {
    plot_script = options.plot_script.empty() ? find_plot_script() : options.plot_script;
    if (!plot_script.empty()) plot_script = fs::absolute(plot_script, ec).string();
    if (!is_executable(options.python)) {
      result.notes.push_back("plots skipped: " + options.python + " not found");
      plots = false;
    } else if (plot_script.empty() || !fs::is_regular_file(plot_script, ec)) {
      result.notes.push_back("plots skipped: scripts/plot_run.py not found");
      plots = false;
    }
  }

  // Progress: each scenario gets an equal share, 85% of it for the simulation.
  const double share = 1.0 / static_cast<double>(options.scenarios.size());
  bool matplotlib_missing_noted = false;
  for (size_t si = 0; si < options.scenarios.size(); ++si) {
    cancel.throw_if_cancelled();
    const std::string& scenario = options.scenarios[si];
    const fs::path scenario_dir = dir / scenario;
    const fs::path log_dir = scenario_dir / "log";
    const double begin = share * static_cast<double>(si);
    progress.begin_stage("simulating " + scenario, begin, begin + 0.85 * share);
    std::vector<std::string> overrides = options.sim_overrides;
    overrides.push_back("scenario.seed=" + std::to_string(options.seed));
    if (options.duration_s) {
      std::ostringstream d;
      d << std::setprecision(17) << *options.duration_s;
      overrides.push_back("scenario.duration_s=" + d.str());
    }
    const sim::SimulationOptions sim_options =
        sim::load_simulation_options(scenario, "", overrides);
    fs::create_directories(scenario_dir, ec);
    if (ec) throw Error(scenario_dir.string() + ": cannot create (" + ec.message() + ")");
    Progress sim_progress([&progress](double f, std::string_view) { progress.report(f); });
    sim::simulate(sim_options, log_dir.string(), true, sim_progress, cancel);
    const LogTruth truth = read_log_truth(log_dir.string());

    progress.begin_stage("evaluating " + scenario, begin + 0.85 * share, begin + share);
    for (size_t ci = 0; ci < configs.size(); ++ci) {
      cancel.throw_if_cancelled();
      const SuiteConfiguration& config = *configs[ci];
      RunResult r;
      r.scenario = scenario;
      r.configuration = config.name;
      const auto run_start = std::chrono::steady_clock::now();
      if (!config.run) {
        r.status = RunStatus::pending;
        r.note = "not implemented yet";
      } else {
        const fs::path work = scenario_dir / config.name;
        fs::remove_all(work, ec);
        fs::create_directories(work, ec);
        if (ec) throw Error(work.string() + ": cannot create (" + ec.message() + ")");
        try {
          const RunContext ctx{log_dir.string(), work.string(), &cancel};
          const RunOutput out = config.run(ctx);
          evaluate_run(out, truth, work, log_dir, r);
          r.status = RunStatus::ok;
        } catch (const Cancelled&) {
          throw;
        } catch (const SkipRun& e) {
          r.status = RunStatus::skipped;
          r.note = e.what();
        } catch (const std::exception& e) {
          r.status = RunStatus::failed;
          r.note = e.what();
          spdlog::warn("eval suite: {} on {}: {}", config.name, scenario, e.what());
        }
        if (r.status == RunStatus::ok && plots) {
          std::vector<std::string> argv{options.python,
                                        plot_script,
                                        "--reference",
                                        (work / "reference.tum").string(),
                                        "--estimate",
                                        (work / "estimate.tum").string(),
                                        "--errors",
                                        (work / "errors.csv").string(),
                                        "--scenario",
                                        (log_dir / "scenario.yaml").string(),
                                        "--out-dir",
                                        work.string(),
                                        "--title",
                                        scenario + " / " + config.name};
          if (fs::exists(work / "modes.csv", ec)) {
            argv.push_back("--modes");
            argv.push_back((work / "modes.csv").string());
          }
          const int rc = run_program(argv, "", (work / "plot.log").string());
          if (rc == 0) {
            r.plots = true;
          } else if (rc == 3) {  // plot_run.py: matplotlib or yaml missing
            if (!matplotlib_missing_noted) {
              result.notes.push_back("plots skipped: " + options.python +
                                     " has no matplotlib/yaml (Debian python3-matplotlib)");
              matplotlib_missing_noted = true;
            }
            spdlog::warn("eval suite: plots skipped, {} has no matplotlib", options.python);
          } else {
            spdlog::warn("eval suite: plotting {} on {} failed (status {}, see {})", config.name,
                         scenario, rc, (work / "plot.log").string());
          }
        }
      }
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start)
                     .count();
      result.runs.push_back(r);
      progress.report(static_cast<double>(ci + 1) / static_cast<double>(configs.size()));
    }
  }

  // ---- the tables ---------------------------------------------------------------------------
  bool any_antenna = false, any_position_only = false;
  for (const auto& r : result.runs) {
    if (r.status == RunStatus::ok && r.point == EstimatePoint::antenna) any_antenna = true;
    if (r.status == RunStatus::ok && !r.ate_rotation_rmse_deg) any_position_only = true;
  }
  const std::string date = utc_now_iso();
  const std::string machine = machine_description();
  const std::string duration =
      options.duration_s ? fixed(*options.duration_s, 1) + " s" : std::string("preset durations");
  std::vector<std::string> notes;
  notes.push_back(
      "Cells: ENU RMSE (3D, no alignment) / ATE (translation RMSE after SE3 Umeyama alignment), "
      "metres.");
  if (any_antenna) {
    notes.push_back(
        "GNSS-only rows estimate the antenna: they are compared with the ground truth moved to "
        "the antenna (IMU pose * lever arm from scenario.yaml truth).");
  }
  if (any_position_only) {
    notes.push_back("Position-only rows: rotation metrics not applicable.");
  }
  for (const auto& n : result.notes) notes.push_back(n);
  for (const auto& r : result.runs) {
    if (r.status == RunStatus::skipped || r.status == RunStatus::failed) {
      notes.push_back(r.configuration + " on " + r.scenario + " " + to_string(r.status) + ": " +
                      r.note);
    }
  }
  bool any_pending = false;
  for (const auto& r : result.runs) any_pending |= r.status == RunStatus::pending;
  if (any_pending) notes.push_back("pending: the configuration is not implemented yet.");

  std::ostringstream md;
  md << "# livgo eval suite\n\n";
  md << "- seed: " << options.seed << "\n";
  md << "- duration: " << duration << "\n";
  md << "- machine: " << machine << "\n";
  md << "- date: " << date << "\n\n";
  md << "| configuration |";
  for (const auto& s : options.scenarios) md << " " << s << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < options.scenarios.size(); ++i) md << " --- |";
  md << "\n";
  for (const auto* c : configs) {
    md << "| " << c->name << " |";
    for (const auto& s : options.scenarios) {
      for (const auto& r : result.runs) {
        if (r.scenario == s && r.configuration == c->name) md << " " << cell_text(r) << " |";
      }
    }
    md << "\n";
  }
  md << "\nCoverage (epochs with a solution / epochs in the log):\n\n| configuration |";
  for (const auto& s : options.scenarios) md << " " << s << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < options.scenarios.size(); ++i) md << " --- |";
  md << "\n";
  for (const auto* c : configs) {
    md << "| " << c->name << " |";
    for (const auto& s : options.scenarios) {
      for (const auto& r : result.runs) {
        if (r.scenario != s || r.configuration != c->name) continue;
        md << " " << (r.status == RunStatus::ok ? fixed(100.0 * r.coverage, 1) + " %" : "-")
           << " |";
      }
    }
    md << "\n";
  }
  md << "\nNotes:\n\n";
  for (const auto& n : notes) md << "- " << n << "\n";
  md << "\nConfigurations:\n\n";
  for (const auto* c : configs) md << "- `" << c->name << "`: " << c->description << "\n";

  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json js;
  js["seed"] = options.seed;
  js["duration_s"] = options.duration_s ? nlohmann::json(*options.duration_s) : nlohmann::json();
  js["machine"] = machine;
  js["date"] = date;
  js["wall_s"] = result.wall_s;
  js["scenarios"] = options.scenarios;
  js["notes"] = notes;
  js["configurations"] = nlohmann::json::array();
  for (const auto* c : configs) {
    js["configurations"].push_back({{"name", c->name}, {"description", c->description}});
  }
  js["runs"] = nlohmann::json::array();
  for (const auto& r : result.runs) {
    nlohmann::json j{{"scenario", r.scenario},
                     {"configuration", r.configuration},
                     {"status", to_string(r.status)}};
    if (!r.note.empty()) j["note"] = r.note;
    if (r.status == RunStatus::ok) {
      if (r.local_frame) {
        j["enu_rmse_m"] = nullptr;
      } else {
        j["enu_rmse_m"] = {{"horizontal", r.enu_horizontal_rmse_m},
                           {"vertical", r.enu_vertical_rmse_m},
                           {"3d", r.enu_rmse_3d_m}};
      }
      for (const auto& [name, value] : r.figures) j["figures"][name] = value;
      j["ate_se3_rmse_m"] = r.ate_rmse_m;
      j["ate_se3_rotation_rmse_deg"] =
          r.ate_rotation_rmse_deg ? nlohmann::json(*r.ate_rotation_rmse_deg) : nlohmann::json();
      j["coverage"] = r.coverage;
      j["matched_poses"] = r.matched;
      j["compared_point"] = r.point == EstimatePoint::antenna ? "antenna" : "imu";
      j["plots"] = r.plots;
      j["wall_s"] = r.wall_s;
      j["folder"] = (fs::path(r.scenario) / r.configuration).string();
    }
    js["runs"].push_back(j);
  }
  result.notes = notes;
  result.table_md = (dir / "table.md").string();
  result.table_json = (dir / "table.json").string();
  write_text(result.table_md, md.str());
  write_text(result.table_json, js.dump(2) + "\n");
  progress.finish();
  return result;
}

}  // namespace livgo::eval
