#pragma once
// `livgo eval suite`: the ablation table. Simulates each scenario, runs each configuration of
// the registry on the simulated log, evaluates every estimate against the ground truth and
// writes table.md / table.json (ENU RMSE and SE3 ATE per scenario and configuration, like the
// paper's Table I) plus per-run estimate.tum, eval.json and plots. No printing: progress goes
// through core/progress.hpp, diagnostics through the logger.
//
// Layout of the output folder DIR:
//   DIR/<scenario>/log/                       the simulated log (sim::simulate)
//   DIR/<scenario>/<config>/estimate.tum      the estimate (ENU at the log's origin)
//   DIR/<scenario>/<config>/reference.tum     the ground truth it is compared with (IMU or antenna)
//   DIR/<scenario>/<config>/errors.csv        per matched pose: t_s (scenario time), dE, dN, dU
//   DIR/<scenario>/<config>/modes.csv         Mode A/B timeline, when the run provides one
//   DIR/<scenario>/<config>/eval.json         every figure (eval::to_json) + suite fields
//   DIR/<scenario>/<config>/{trajectory,error}.png   through scripts/plot_run.py
//   DIR/table.md, DIR/table.json
//
// Adding a row: append a SuiteConfiguration to suite_configurations() (suite.cpp) whose run()
// turns a simulated log folder into an estimate.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "eval/tum_io.hpp"

namespace livgo::eval {

// One interval of the estimator's degeneracy-mode timeline, in scenario seconds.
struct ModeInterval {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string mode;  // "A" or "B"
};

// Which point of the rig the estimate's positions describe.
enum class EstimatePoint { imu, antenna };

// What a configuration produced from one log.
struct RunOutput {
  Trajectory estimate;           // ENU at the log's origin (enu_origin set), GPS time
  EstimatePoint point = EstimatePoint::imu;
  bool position_only = false;    // orientation not estimated: rotation metrics not applicable
  // In the run's own world frame (LIO's G: gravity-aligned, yaw and origin arbitrary): only the
  // aligned metrics (ATE/RPE) apply; the ENU cell says n/a.
  bool local_frame = false;
  std::vector<ModeInterval> modes;  // empty when the run has no Mode A/B timeline
  size_t epochs_expected = 0;    // epochs it could have solved (0: use the estimate's own count)
  std::vector<std::string> notes;
  // Run-specific figures for eval.json and table.json ("frame_median_ms", ...).
  std::vector<std::pair<std::string, double>> figures;
};

// Where a configuration runs.
struct RunContext {
  std::string log_dir;   // DIR/<scenario>/log: gnss.obs, gnss.nav, groundtruth.tum, ...
  std::string work_dir;  // DIR/<scenario>/<config>: created, empty, the run's own scratch space
  const CancelToken* cancel = nullptr;
};

// Thrown by a configuration that cannot run on this machine (missing tool): the row is kept,
// the cell says "skipped" and the message becomes a note.
class SkipRun : public Error {
 public:
  using Error::Error;
};

struct SuiteConfiguration {
  std::string name;
  std::string description;
  // Empty: a planned row (shown as "pending" until its issue provides the function).
  std::function<RunOutput(const RunContext&)> run;
};

// The registry, in table order.
const std::vector<SuiteConfiguration>& suite_configurations();
// The scenarios the suite knows (the simulator's presets): campus, urban, uav, open.
std::vector<std::string> suite_scenarios();

struct SuiteOptions {
  std::vector<std::string> scenarios{"campus", "urban", "uav", "open"};
  std::vector<std::string> configurations;  // empty: every entry of the registry
  std::optional<double> duration_s;         // unset: each preset's own duration
  int seed = 1;
  std::string output_dir;
  bool replace_existing = false;            // may DIR already hold a suite? (else an error)
  std::vector<std::string> sim_overrides;   // extra `section.key=value` for every simulation
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;                  // empty: scripts/plot_run.py found near the program
};

enum class RunStatus { ok, skipped, failed, pending };
const char* to_string(RunStatus status);

struct RunResult {
  std::string scenario;
  std::string configuration;
  RunStatus status = RunStatus::pending;
  std::string note;             // why skipped/failed; empty when ok
  // Filled when ok:
  double enu_horizontal_rmse_m = 0.0;
  double enu_vertical_rmse_m = 0.0;
  double enu_rmse_3d_m = 0.0;   // align none
  double ate_rmse_m = 0.0;      // align se3, translation
  std::optional<double> ate_rotation_rmse_deg;  // unset: position-only estimate
  double coverage = 0.0;        // epochs with a solution / epochs expected
  size_t matched = 0;
  EstimatePoint point = EstimatePoint::imu;
  bool local_frame = false;     // ENU figures not meaningful (see RunOutput::local_frame)
  std::vector<std::pair<std::string, double>> figures;  // RunOutput::figures
  bool plots = false;           // trajectory.png and error.png written
  double wall_s = 0.0;
};

struct SuiteResult {
  std::vector<RunResult> runs;  // scenario-major, configurations in registry order
  std::vector<std::string> notes;
  std::string table_md, table_json;
  double wall_s = 0.0;
};

// Throws Error for an unknown scenario or configuration name (before simulating anything),
// a non-positive duration, or an output folder that exists and is not empty without
// replace_existing. A configuration that fails on one log is recorded (status failed), not thrown.
SuiteResult run_suite(const SuiteOptions& options, Progress& progress, const CancelToken& cancel);

// What the simulator wrote about a log besides the sensor data: the ground truth and, from
// scenario.yaml, the hidden truth and the timeline of events (scenario seconds).
struct TimelineEvent {
  std::string event;
  double start_s = 0.0;
  double end_s = 0.0;
};
struct LogTruth {
  Trajectory gt;  // groundtruth.tum
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  double start_gpst_s = 0.0;        // scenario time 0
  double gnss_time_offset_s = 0.0;  // GNSS clock minus recorder clock
  std::vector<TimelineEvent> timeline;
  bool during(const std::string& event, double t_s) const;
};
// Throws InputError naming the file when groundtruth.tum or scenario.yaml is unusable.
LogTruth read_log_truth(const std::string& log_dir);

// Pieces used by the configurations and tests.
// The ground truth (IMU poses) moved to the point `lever_arm` in the IMU frame (same orientation).
Trajectory move_to_lever_arm(const Trajectory& imu_truth, const Eigen::Vector3d& lever_arm);
// rnx2rtkp's ECEF solution file (-e, out-timeform=tow) as a position-only trajectory in the ENU
// frame at `origin`. Throws InputError naming the file for a malformed data line.
Trajectory read_rtklib_ecef_pos(const std::string& path, const geo::Geodetic& origin);

}  // namespace livgo::eval
