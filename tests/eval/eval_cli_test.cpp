// End-to-end: `livgo eval` on files written here, checked against figures computed here
// independently (Horn's closed-form quaternion alignment, not the Umeyama code under test).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

// CMake defines LIVGO_BINARY_DIR. Compiled standalone (g++ ... tests/eval/*.cpp, from the
// repository root) the tests use ./build/livgo and skip while it has no `eval` command yet.
#ifndef LIVGO_BINARY_DIR
#define LIVGO_BINARY_DIR "build"
#define LIVGO_EVAL_CLI_STANDALONE 1
#endif
#include "tests/cli/run_command.hpp"

namespace livgo {
namespace {

using test::run_livgo;

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifdef LIVGO_EVAL_CLI_STANDALONE
    if (run_livgo("--help").output.find("\n  eval ") == std::string::npos) {
      GTEST_SKIP() << LIVGO_BINARY_DIR "/livgo has no eval command (standalone build)";
    }
#endif
  }
};

struct Pose {
  long long time_ns;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

std::filesystem::path work_dir() {
  const auto dir = std::filesystem::temp_directory_path() / "livgo_eval_cli_test";
  std::filesystem::create_directories(dir);
  return dir;
}

std::string write_tum(const std::string& name, const std::vector<Pose>& poses) {
  const std::string path = (work_dir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fprintf(f, "# livgo enu origin: 31.025600000 121.442000000 12.0000\n");
  for (const Pose& x : poses) {
    std::fprintf(f, "%lld.%09lld %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n",
                 x.time_ns / 1000000000LL, x.time_ns % 1000000000LL, x.p.x(), x.p.y(), x.p.z(),
                 x.q.x(), x.q.y(), x.q.z(), x.q.w());
  }
  std::fclose(f);
  return path;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::vector<Pose> ground_truth() {
  std::vector<Pose> poses;
  for (int i = 0; i < 600; ++i) {  // 60 s at 10 Hz: a climbing loop
    const double s = 0.1 * i;
    Pose x;
    x.time_ns = 1400000000LL * 1000000000LL + i * 100000000LL;
    x.p = Eigen::Vector3d(30.0 * std::cos(0.1 * s), 20.0 * std::sin(0.1 * s), 0.2 * s);
    x.q = Eigen::AngleAxisd(0.1 * s + M_PI / 2, Eigen::Vector3d::UnitZ());
    poses.push_back(x);
  }
  return poses;
}

// Rotated, translated and noised copy (2 cm per axis, about 0.3 degree).
std::vector<Pose> noised_copy(const std::vector<Pose>& gt, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& t) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.02), angle(0.0, 0.005);
  std::vector<Pose> est;
  for (const Pose& g : gt) {
    Pose e = g;
    e.p = R * g.p + t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Quaterniond wobble(Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()));
    e.q = (Eigen::Quaterniond(R) * g.q * wobble).normalized();
    est.push_back(e);
  }
  return est;
}

// Horn (1987): the rotation est -> gt is the eigenvector of the largest eigenvalue of N.
double horn_ate_rmse(const std::vector<Pose>& gt, const std::vector<Pose>& est) {
  Eigen::Vector3d cg = Eigen::Vector3d::Zero(), ce = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < gt.size(); ++i) {
    cg += gt[i].p;
    ce += est[i].p;
  }
  cg /= gt.size();
  ce /= gt.size();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < gt.size(); ++i) S += (est[i].p - ce) * (gt[i].p - cg).transpose();
  Eigen::Matrix4d N;
  N << S(0, 0) + S(1, 1) + S(2, 2), S(1, 2) - S(2, 1), S(2, 0) - S(0, 2), S(0, 1) - S(1, 0),
      S(1, 2) - S(2, 1), S(0, 0) - S(1, 1) - S(2, 2), S(0, 1) + S(1, 0), S(2, 0) + S(0, 2),
      S(2, 0) - S(0, 2), S(0, 1) + S(1, 0), -S(0, 0) + S(1, 1) - S(2, 2), S(1, 2) + S(2, 1),
      S(0, 1) - S(1, 0), S(2, 0) + S(0, 2), S(1, 2) + S(2, 1), -S(0, 0) - S(1, 1) + S(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(N);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);  // eigenvalues ascend
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized().toRotationMatrix();
  const Eigen::Vector3d t = cg - R * ce;
  double sum_sq = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) sum_sq += (gt[i].p - (R * est[i].p + t)).squaredNorm();
  return std::sqrt(sum_sq / gt.size());
}

double unaligned_rmse(const std::vector<Pose>& gt, const std::vector<Pose>& est) {
  double sum_sq = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) sum_sq += (gt[i].p - est[i].p).squaredNorm();
  return std::sqrt(sum_sq / gt.size());
}

TEST_F(EvalCli, ReproducesHandComputedAteOfRotatedTranslatedNoisedCopy) {
  const std::vector<Pose> gt = ground_truth();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  const std::vector<Pose> est = noised_copy(gt, R, Eigen::Vector3d(40.0, -25.0, 3.0));
  const std::string gt_path = write_tum("gt.tum", gt), est_path = write_tum("est.tum", est);
  const std::string json_path = (work_dir() / "se3.json").string();
  const auto r = run_livgo("eval --gt " + gt_path + " --est " + est_path + " --json " + json_path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ATE translation"), std::string::npos) << r.output;
  const nlohmann::json j = read_json(json_path);
  EXPECT_EQ(j["matched_poses"], 600);
  EXPECT_EQ(j["options"]["align"], "se3");
  const double expected = horn_ate_rmse(gt, est);
  EXPECT_GT(expected, 0.02);  // the noise is what remains: about sqrt(3) * 2 cm
  EXPECT_LT(expected, 0.05);
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), expected, 1e-6);
  EXPECT_NEAR(j["enu_unaligned"]["rmse_3d_m"].get<double>(), unaligned_rmse(gt, est), 1e-6);
}

TEST_F(EvalCli, AlignNoneReportsTheRawDifference) {
  const std::vector<Pose> gt = ground_truth();
  const std::vector<Pose> est =
      noised_copy(gt, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  const std::string gt_path = write_tum("gt_none.tum", gt),
                    est_path = write_tum("est_none.tum", est);
  const std::string json_path = (work_dir() / "none.json").string();
  const auto r = run_livgo("eval --gt " + gt_path + " --est " + est_path + " --align none --json " +
                           json_path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = read_json(json_path);
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), unaligned_rmse(gt, est), 1e-6);
  EXPECT_NEAR(j["enu_unaligned"]["vertical_rmse_m"].get<double>(), 1.0, 0.01);
}

TEST_F(EvalCli, MalformedEstimateNamesFileAndLine) {
  const std::string gt_path = write_tum("gt_bad.tum", ground_truth());
  const std::string est_path = (work_dir() / "est_bad.tum").string();
  std::ofstream(est_path)
      << "# comment\n1400000000.0 0 0 0 0 0 0 1\n1400000000.1 0 0 zero 0 0 0 1\n";
  const auto r = run_livgo("eval --gt " + gt_path + " --est " + est_path);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(est_path + ":3: field 4 'zero' is not a finite number"),
            std::string::npos)
      << r.output;
}

TEST_F(EvalCli, MissingGroundTruthIsUsageError) {
  const auto r = run_livgo("eval --est /nonexistent.tum");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace livgo
