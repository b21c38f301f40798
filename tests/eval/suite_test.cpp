// `livgo eval suite`: a short suite run on the open-sky scenario (rtklib_spp row within 5 m),
// the pieces it is built from (rnx2rtkp solution reader, lever-arm move), its errors, and the
// CLI wiring under `livgo eval`.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "eval/suite.hpp"

// CMake defines LIVGO_SOURCE_DIR (for scripts/plot_run.py); standalone builds run from the
// repository root.
#ifndef LIVGO_SOURCE_DIR
#define LIVGO_SOURCE_DIR "."
#endif

namespace livgo::cli {
// app/commands.hpp declares these; repeated here so the test does not depend on its edit order.
void register_eval_command(CLI::App& app);
void register_eval_suite_command(CLI::App& app);
}  // namespace livgo::cli

namespace livgo {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("livgo_suite_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool have_rnx2rtkp() { return std::system("test -x /usr/bin/rnx2rtkp") == 0; }
bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, yaml' >/dev/null 2>&1") == 0;
}

// One short suite for all the checks below (simulating is the slow part).
class SuiteRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("open"));
    eval::SuiteOptions options;
    options.scenarios = {"open"};
    options.duration_s = 20.0;
    options.seed = 3;
    options.output_dir = dir_->string();
    // No row reads the camera yet: it would only cost time.
    options.sim_overrides = {"scenario.camera=false"};
    options.plot_script = std::string(LIVGO_SOURCE_DIR) + "/scripts/plot_run.py";
    fractions_ = new std::vector<double>;
    Progress progress([](double f, std::string_view) { fractions_->push_back(f); });
    CancelToken cancel;
    result_ = new eval::SuiteResult(eval::run_suite(options, progress, cancel));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete result_;
    delete fractions_;
  }
  static const eval::RunResult* spp() {
    for (const auto& r : result_->runs)
      if (r.configuration == "rtklib_spp") return &r;
    return nullptr;
  }

  static fs::path* dir_;
  static eval::SuiteResult* result_;
  static std::vector<double>* fractions_;
};
fs::path* SuiteRun::dir_ = nullptr;
eval::SuiteResult* SuiteRun::result_ = nullptr;
std::vector<double>* SuiteRun::fractions_ = nullptr;

TEST_F(SuiteRun, WritesTablesWithTheSppRow) {
  ASSERT_TRUE(fs::is_regular_file(*dir_ / "table.md"));
  ASSERT_TRUE(fs::is_regular_file(*dir_ / "table.json"));
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "open" / "log" / "gnss.obs"));
  const std::string md = slurp(*dir_ / "table.md");
  EXPECT_NE(md.find("| configuration | open |"), std::string::npos) << md;
  EXPECT_NE(md.find("| rtklib_spp |"), std::string::npos) << md;
  EXPECT_NE(md.find("- seed: 3"), std::string::npos) << md;
  EXPECT_NE(md.find("- duration: 20.0 s"), std::string::npos) << md;
  EXPECT_NE(md.find("- machine: "), std::string::npos) << md;
  EXPECT_NE(md.find("| lio | n/a / "), std::string::npos) << md;  // G is not georeferenced
  // Every row of the registry runs now (none pending); the GNSS-only filter always solves.
  EXPECT_EQ(md.find("pending"), std::string::npos) << md;
  EXPECT_NE(md.find("| lio_gnss_full |"), std::string::npos) << md;
  EXPECT_NE(md.find("Coverage (epochs with a solution"), std::string::npos) << md;

  const auto js = nlohmann::json::parse(slurp(*dir_ / "table.json"));
  EXPECT_EQ(js["seed"], 3);
  EXPECT_EQ(js["scenarios"], nlohmann::json::array({"open"}));
  bool found = false;
  for (const auto& run : js["runs"]) {
    if (run["configuration"] != "rtklib_spp") continue;
    found = true;
    EXPECT_EQ(run["scenario"], "open");
    if (have_rnx2rtkp()) {
      EXPECT_EQ(run["status"], "ok") << run.dump();
      EXPECT_EQ(run["compared_point"], "antenna");
      EXPECT_TRUE(run["ate_se3_rotation_rmse_deg"].is_null());
    } else {
      EXPECT_EQ(run["status"], "skipped") << run.dump();
    }
  }
  EXPECT_TRUE(found);
  bool filter_ok = false;
  for (const auto& run : js["runs"]) {
    if (run["configuration"] == "gnss_filter") filter_ok = run["status"] == "ok";
  }
  EXPECT_TRUE(filter_ok);
}

TEST_F(SuiteRun, LioRowRunsAndFindsTheOpenFieldDegenerate) {
  const auto js = nlohmann::json::parse(slurp(*dir_ / "table.json"));
  bool found = false;
  for (const auto& run : js["runs"]) {
    if (run["configuration"] != "lio") continue;
    found = true;
    ASSERT_EQ(run["status"], "ok") << run.dump();
    EXPECT_TRUE(run["enu_rmse_m"].is_null());
    // Ground only: the LiDAR constrains height, roll and pitch, nothing else (issue: >= 90 %).
    EXPECT_GE(run["figures"]["degenerate_fraction"].get<double>(), 0.9) << run.dump();
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "open" / "lio" / "modes.csv"));
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "open" / "lio" / "map" / "trajectory_local.tum"));
}

TEST_F(SuiteRun, SppIsWithinFiveMetresInOpenSky) {
  if (!have_rnx2rtkp()) GTEST_SKIP() << "/usr/bin/rnx2rtkp absent (Debian package rtklib)";
  const eval::RunResult* r = spp();
  ASSERT_NE(r, nullptr);
  ASSERT_EQ(r->status, eval::RunStatus::ok) << r->note;
  EXPECT_GT(r->enu_rmse_3d_m, 0.0);
  EXPECT_LT(r->enu_rmse_3d_m, 5.0);
  EXPECT_LT(r->enu_horizontal_rmse_m, 5.0);
  EXPECT_LE(r->ate_rmse_m, r->enu_rmse_3d_m + 1e-9);  // alignment can only lower the RMSE
  EXPECT_GT(r->coverage, 0.95);
  EXPECT_EQ(r->point, eval::EstimatePoint::antenna);
  EXPECT_FALSE(r->ate_rotation_rmse_deg.has_value());
  const fs::path run = *dir_ / "open" / "rtklib_spp";
  EXPECT_TRUE(fs::is_regular_file(run / "estimate.tum"));
  const auto js = nlohmann::json::parse(slurp(run / "eval.json"));
  EXPECT_EQ(js["compared_point"], "antenna");
  EXPECT_NEAR(js["enu_rmse_m"]["3d"].get<double>(), r->enu_rmse_3d_m, 1e-12);
  EXPECT_EQ(js["align_none"]["options"]["align"], "none");
  EXPECT_EQ(js["align_se3"]["options"]["align"], "se3");
}

TEST_F(SuiteRun, PlotsExistWhenMatplotlibIsAvailable) {
  if (!have_rnx2rtkp()) GTEST_SKIP() << "/usr/bin/rnx2rtkp absent";
  const fs::path run = *dir_ / "open" / "rtklib_spp";
  if (!have_matplotlib()) {
    EXPECT_FALSE(spp()->plots);
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  }
  EXPECT_TRUE(spp()->plots) << slurp(run / "plot.log");
  for (const char* name : {"trajectory.png", "error.png"}) {
    ASSERT_TRUE(fs::is_regular_file(run / name)) << name;
    EXPECT_GT(fs::file_size(run / name), 10000u) << name;
    std::ifstream in(run / name, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << name;
  }
}

TEST_F(SuiteRun, ProgressIsMonotonicAndFinishes) {
  ASSERT_FALSE(fractions_->empty());
  for (size_t i = 1; i < fractions_->size(); ++i) EXPECT_GE((*fractions_)[i], (*fractions_)[i - 1]);
  EXPECT_DOUBLE_EQ(fractions_->back(), 1.0);
}

TEST(Suite, PlotsAreSkippedWithANoteWithoutMatplotlib) {
  if (!have_rnx2rtkp()) GTEST_SKIP() << "/usr/bin/rnx2rtkp absent";
  const fs::path dir = temp_dir("no_matplotlib");
  fs::create_directories(dir);
  // A stand-in interpreter that fails the way plot_run.py does when matplotlib is missing.
  const fs::path fake_python = dir / "python3";
  std::ofstream(fake_python) << "#!/bin/sh\nexit 3\n";
  fs::permissions(fake_python, fs::perms::owner_all);
  eval::SuiteOptions options;
  options.scenarios = {"open"};
  options.configurations = {"rtklib_spp"};
  options.duration_s = 5.0;
  options.output_dir = (dir / "out").string();
  options.sim_overrides = {"scenario.camera=false", "scenario.lidar=false"};
  options.python = fake_python.string();
  options.plot_script = std::string(LIVGO_SOURCE_DIR) + "/scripts/plot_run.py";
  Progress progress;
  CancelToken cancel;
  const eval::SuiteResult result = eval::run_suite(options, progress, cancel);
  ASSERT_EQ(result.runs.size(), 1u);
  EXPECT_EQ(result.runs[0].status, eval::RunStatus::ok) << result.runs[0].note;
  EXPECT_FALSE(result.runs[0].plots);
  EXPECT_FALSE(fs::exists(dir / "out" / "open" / "rtklib_spp" / "trajectory.png"));
  EXPECT_NE(slurp(dir / "out" / "table.md").find("plots skipped"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Suite, UnknownScenarioIsAnErrorBeforeAnythingIsWritten) {
  const fs::path dir = temp_dir("bad_scenario");
  eval::SuiteOptions options;
  options.scenarios = {"open", "moon"};
  options.output_dir = dir.string();
  Progress progress;
  CancelToken cancel;
  try {
    eval::run_suite(options, progress, cancel);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scenario 'moon'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Suite, UnknownConfigurationAndBadDurationAreErrors) {
  const fs::path dir = temp_dir("bad_config");
  eval::SuiteOptions options;
  options.scenarios = {"open"};
  options.output_dir = dir.string();
  options.configurations = {"magic"};
  Progress progress;
  CancelToken cancel;
  EXPECT_THROW(eval::run_suite(options, progress, cancel), Error);
  options.configurations = {"rtklib_spp"};
  options.duration_s = -1.0;
  EXPECT_THROW(eval::run_suite(options, progress, cancel), Error);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Suite, NonEmptyOutputFolderNeedsReplace) {
  const fs::path dir = temp_dir("non_empty");
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "x";
  eval::SuiteOptions options;
  options.scenarios = {"open"};
  options.output_dir = dir.string();
  Progress progress;
  CancelToken cancel;
  EXPECT_THROW(eval::run_suite(options, progress, cancel), Error);
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
  fs::remove_all(dir);
}

TEST(Suite, RegistryStartsWithTheGnssOnlyRow) {
  const auto& configs = eval::suite_configurations();
  ASSERT_FALSE(configs.empty());
  EXPECT_EQ(configs.front().name, "rtklib_spp");
  EXPECT_TRUE(static_cast<bool>(configs.front().run));
  for (const auto& c : configs) EXPECT_FALSE(c.description.empty()) << c.name;
}

TEST(Suite, LeverArmMovesWithTheOrientation) {
  eval::Trajectory t;
  eval::StampedPose p;
  p.time = Time::from_seconds(1400000000.0);
  p.position = Eigen::Vector3d(1, 2, 3);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  t.poses.push_back(p);
  const eval::Trajectory moved = eval::move_to_lever_arm(t, Eigen::Vector3d(1, 0, 0.5));
  EXPECT_TRUE(moved.poses[0].position.isApprox(Eigen::Vector3d(1, 3, 3.5), 1e-12))
      << moved.poses[0].position.transpose();
  EXPECT_TRUE(moved.poses[0].orientation.isApprox(p.orientation));
}

TEST(Suite, ReadsRnx2rtkpEcefSolutions) {
  const fs::path dir = temp_dir("pos");
  fs::create_directories(dir);
  const geo::Geodetic origin{31.03, 121.45, 5.0};
  const geo::EnuFrame enu(origin);
  const Eigen::Vector3d a = enu.to_ecef(Eigen::Vector3d(10, -20, 3));
  const Eigen::Vector3d b = enu.to_ecef(Eigen::Vector3d(11, -19, 2.5));
  {
    std::ofstream out(dir / "sol.pos");
    out.precision(4);
    out << std::fixed << "% program   : RTKLIB ver.2.4.3\n%  GPST   x-ecef(m) ...\n"
        << "2320 126018.000 " << a.x() << " " << a.y() << " " << a.z() << " 5 29 1.6 2.9 1.6\n"
        << "2320 126018.100 " << b.x() << " " << b.y() << " " << b.z() << " 5 29 1.6 2.9 1.6\n";
  }
  const eval::Trajectory t = eval::read_rtklib_ecef_pos((dir / "sol.pos").string(), origin);
  ASSERT_EQ(t.poses.size(), 2u);
  ASSERT_TRUE(t.enu_origin.has_value());
  EXPECT_EQ(t.poses[0].time.ns(), Time::from_week_tow(2320, 126018.0).ns());
  EXPECT_EQ(t.poses[1].time.ns() - t.poses[0].time.ns(), 100000000);
  EXPECT_LT((t.poses[0].position - Eigen::Vector3d(10, -20, 3)).norm(), 1e-3);
  EXPECT_LT((t.poses[1].position - Eigen::Vector3d(11, -19, 2.5)).norm(), 1e-3);
  EXPECT_TRUE(t.poses[0].orientation.isApprox(Eigen::Quaterniond::Identity()));

  std::ofstream(dir / "bad.pos") << "% header\n2320 126018.000 1 2\n";
  try {
    eval::read_rtklib_ecef_pos((dir / "bad.pos").string(), origin);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pos:2:"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "empty.pos") << "% header only\n";
  EXPECT_THROW(eval::read_rtklib_ecef_pos((dir / "empty.pos").string(), origin), InputError);
  fs::remove_all(dir);
}

// The CLI: `livgo eval suite` parses under `eval` (whose --gt/--est stay required without it).
std::vector<std::string> reversed_args(std::vector<std::string> args) {
  return std::vector<std::string>(args.rbegin(), args.rend());  // CLI11's vector form
}

TEST(SuiteCli, BadScenarioNameIsAUsageError) {
  CLI::App app{"test", "livgo"};
  cli::register_eval_command(app);
  cli::register_eval_suite_command(app);
  auto args = reversed_args({"eval", "suite", "--scenarios", "open,moon", "-o", "/tmp/x"});
  EXPECT_THROW(app.parse(args), CLI::ValidationError);
}

TEST(SuiteCli, SuiteNeedsAnOutputFolderButNotGtOrEst) {
  {
    CLI::App app{"test", "livgo"};
    cli::register_eval_command(app);
    cli::register_eval_suite_command(app);
    auto args = reversed_args({"eval", "suite", "--scenarios", "open"});
    try {
      app.parse(args);
      FAIL() << "no error";
    } catch (const CLI::RequiredError& e) {
      EXPECT_NE(std::string(e.what()).find("--output"), std::string::npos) << e.what();
    }
  }
  {
    // A valid `eval suite` line up to the run itself: point -o at a non-empty folder without
    // --force so the library refuses before simulating (a livgo::Error, not a CLI error).
    const fs::path dir = temp_dir("cli_non_empty");
    fs::create_directories(dir);
    std::ofstream(dir / "keep.txt") << "x";
    CLI::App app{"test", "livgo"};
    cli::register_eval_command(app);
    cli::register_eval_suite_command(app);
    auto args = reversed_args({"eval", "suite", "--scenarios", "open", "-o", dir.string()});
    EXPECT_THROW(app.parse(args), Error);
    fs::remove_all(dir);
  }
}

TEST(SuiteCli, PlainEvalStillRequiresGtAndEst) {
  CLI::App app{"test", "livgo"};
  cli::register_eval_command(app);
  cli::register_eval_suite_command(app);
  auto args = reversed_args({"eval"});
  EXPECT_THROW(app.parse(args), CLI::ParseError);
}

}  // namespace
}  // namespace livgo
