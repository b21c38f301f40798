// End-to-end checks of `livgo simulate`: what a user gets in the output folder, read back by
// independent readers (Debian's python rosbag, RTKLIB's rnx2rtkp, our own RINEX reader).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "tests/cli/run_command.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;
using test::run_livgo;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "livgo_simulate_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

struct TumPose {
  double t;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

std::vector<TumPose> read_tum(const fs::path& path, std::string* first_line) {
  std::ifstream in(path);
  std::vector<TumPose> poses;
  std::string line;
  while (std::getline(in, line)) {
    if (first_line && first_line->empty()) *first_line = line;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    TumPose p;
    double qx, qy, qz, qw;
    s >> p.t >> p.p.x() >> p.p.y() >> p.p.z() >> qx >> qy >> qz >> qw;
    p.q = Eigen::Quaterniond(qw, qx, qy, qz);
    poses.push_back(p);
  }
  return poses;
}

// The short campus log that ctest's simulate.campus_log fixture makes before these run.
class SimulatedCampus : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::path(LIVGO_CAMPUS_LOG);
    if (!fs::exists(dir / "scenario.yaml"))
      GTEST_SKIP() << dir << " missing: run through ctest (fixture simulate.campus_log)";
  }
  fs::path dir;
};

TEST_F(SimulatedCampus, WritesEveryOutput) {
  for (const char* f : {"log.bag", "gnss.obs", "gnss.nav", "groundtruth.tum", "scenario.yaml",
                        "livgo.yaml", "truth_imu_bias.csv", "truth_camera.csv",
                        "truth_gnss_clock.csv", "truth_gnss_nlos.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Nothing else beside the folder (the staging folder is gone).
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".campus.partial"), std::string::npos);
}

TEST_F(SimulatedCampus, GroundTruthIsTumInGpsTimeWithOrigin) {
  std::string first;
  const auto poses = read_tum(dir / "groundtruth.tum", &first);
  EXPECT_EQ(first.rfind("# livgo enu origin: 31.025600000 121.442000000", 0), 0u) << first;
  ASSERT_GE(poses.size(), 600u);  // 100 Hz over 6 s
  EXPECT_NEAR(poses[1].t - poses[0].t, 0.01, 1e-6);
  // 2024-06-24T08:20:00Z (a Monday) is GPS week 2320, day 1; GPS is 18 s ahead of UTC.
  EXPECT_NEAR(poses[0].t, 2320 * 604800.0 + 86400 + 8 * 3600 + 20 * 60 + 18, 1e-6);
  EXPECT_NEAR(poses[0].q.norm(), 1.0, 1e-6);
}

TEST_F(SimulatedCampus, PythonRosbagReadsTopicsTypesAndCounts) {
  if (std::system("/usr/bin/python3 -c 'import rosbag' 2>/dev/null") != 0)
    GTEST_SKIP() << "Debian's python3-rosbag is not installed";
  const std::string script =
      "import rosbag,sys\n"
      "b=rosbag.Bag(sys.argv[1])\n"
      "info=b.get_type_and_topic_info().topics\n"
      "for t in sorted(info): print(t, info[t].msg_type, info[t].message_count)\n"
      "n=sum(1 for _ in b.read_messages())\n"
      "print('read', n)\n";
  const fs::path py = dir.parent_path() / "read_bag.py";
  std::ofstream(py) << script;
  const std::string command = "/usr/bin/python3 " + py.string() + " " + (dir / "log.bag").string();
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe)) out += buffer;
  ASSERT_EQ(pclose(pipe), 0) << out;
  EXPECT_TRUE(contains(out, "/livox/avia/imu sensor_msgs/Imu 12")) << out;  // 6 s x 200 Hz + 1
  EXPECT_TRUE(contains(out, "/livox/avia/lidar livox_ros_driver/CustomMsg 60")) << out;
  EXPECT_TRUE(contains(out, "/camera/color/image_raw/compressed sensor_msgs/CompressedImage 6"))
      << out;
  EXPECT_TRUE(contains(out, "/ublox_driver/range_meas gnss_comm/GnssMeasMsg 6")) << out;
  EXPECT_TRUE(contains(out, "/ublox_driver/ephem gnss_comm/GnssEphemMsg")) << out;
  EXPECT_TRUE(contains(out, "/ublox_driver/glo_ephem gnss_comm/GnssGloEphemMsg")) << out;
  EXPECT_TRUE(contains(out, "/ublox_driver/iono_params gnss_comm/StampedFloat64Array 1")) << out;
  EXPECT_TRUE(contains(out, "/ublox_driver/receiver_lla sensor_msgs/NavSatFix 6")) << out;
}

TEST_F(SimulatedCampus, RinexReadsBackThroughOurReader) {
  const auto nav = rtk::read_rinex_nav({(dir / "gnss.nav").string()});
  const auto obs = rtk::read_rinex_obs((dir / "gnss.obs").string(), &nav);
  EXPECT_GE(obs.epochs.size(), 55u);  // 10 Hz over 6 s (epochs with observations)
  EXPECT_GT(obs.epochs.front().observations.size(), 20u);
}

TEST_F(SimulatedCampus, DescriptionsAreValidConfigs) {
  auto r = run_livgo("config check --config " + (dir / "livgo.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // scenario.yaml re-runs as a scenario file.
  r = run_livgo("simulate --config " + (dir / "scenario.yaml").string() + " --print-config");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node scenario = YAML::LoadFile((dir / "scenario.yaml").string());
  EXPECT_DOUBLE_EQ(scenario["truth"]["gnss_time_offset_s"].as<double>(), 0.12);
  EXPECT_TRUE(scenario["timeline"].IsSequence());
  // livgo.yaml never carries the hidden truth: the lever arm is a 10 cm-rounded guess.
  const YAML::Node rig = YAML::LoadFile((dir / "livgo.yaml").string());
  EXPECT_EQ(rig["rig"]["time"]["bag_to_gps_s"].as<double>(), 18.0);
  EXPECT_NEAR(rig["rig"]["gnss"]["lever_arm_guess"][1].as<double>(), 0.1, 1e-9);  // true 0.05
}

TEST(Simulate, DeterministicForASeed) {
  const fs::path a = scratch("det_a"), b = scratch("det_b");
  ASSERT_EQ(run_livgo("simulate --scenario open --duration 2 --seed 9 -o " + a.string()).exit_code, 0);
  ASSERT_EQ(run_livgo("simulate --scenario open --duration 2 --seed 9 -o " + b.string()).exit_code, 0);
  // Every line equal, but the RINEX header's creation date.
  const auto lines = [](const fs::path& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);)
      if (line.find("PGM / RUN BY / DATE") == std::string::npos) out.push_back(line);
    return out;
  };
  for (const char* f : {"gnss.obs", "gnss.nav", "groundtruth.tum", "scenario.yaml"}) {
    const auto la = lines(a / f), lb = lines(b / f);
    EXPECT_GT(la.size(), 10u) << f;
    EXPECT_TRUE(la == lb) << f << " differs between two runs with the same seed";
  }
}

// Injected failures (gnss.outages, gnss.nlos_injections): no epoch inside the outage, and
// inside the injection every other satellite's code is 100 m longer than without it.
TEST(Simulate, GnssInjectionsDropAndDelay) {
  const fs::path a = scratch("inj_none"), b = scratch("inj");
  ASSERT_EQ(run_livgo("simulate --scenario open --duration 3 --seed 4 --set scenario.camera=false "
                      "--set scenario.lidar=false -o " + a.string()).exit_code, 0);
  const auto r = run_livgo(
      "simulate --scenario open --duration 3 --seed 4 --set scenario.camera=false "
      "--set scenario.lidar=false --set gnss.outages=[1,1.5] "
      "--set gnss.nlos_injections=[2,2.5,100,0.5] -o " + b.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto nav = rtk::read_rinex_nav({(a / "gnss.nav").string()});
  const auto plain = rtk::read_rinex_obs((a / "gnss.obs").string(), &nav);
  const auto injected = rtk::read_rinex_obs((b / "gnss.obs").string(), &nav);
  const Time start = plain.epochs.front().t;
  int delayed = 0, unchanged = 0;
  for (const auto& e : injected.epochs) {
    const double t = diff_seconds(e.t, start);
    // Scenario seconds accumulate in steps of 0.1: stay clear of the window's edges.
    EXPECT_FALSE(t > 1.05 && t < 1.45) << "epoch inside the outage at " << t;
    if (!(t > 2.05 && t < 2.45)) continue;
    for (const auto& p : plain.epochs) {
      if (!(p.t == e.t)) continue;
      ASSERT_EQ(p.observations.size(), e.observations.size());
      for (size_t i = 0; i < e.observations.size(); ++i) {
        const double d = e.observations[i].pseudorange_m - p.observations[i].pseudorange_m;
        if (std::abs(d - 100.0) < 1e-3) ++delayed;
        if (std::abs(d) < 1e-3) ++unchanged;
      }
    }
  }
  EXPECT_GT(delayed, 0);
  EXPECT_GT(unchanged, 0);
  EXPECT_GT(plain.epochs.size(), injected.epochs.size());
  // Malformed lists are one clear error.
  const auto bad = run_livgo("simulate --scenario open --duration 1 --set gnss.outages=[1] -o " +
                             scratch("inj_bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("outages"), std::string::npos) << bad.output;
}

TEST(Simulate, BadInputGivesOneLineAndLeavesNothing) {
  auto r = run_livgo("simulate --scenario moon -o /tmp/livgo_simulate_test/x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "moon")) << r.output;

  const fs::path dir = scratch("bad");
  fs::create_directories(dir);
  std::ofstream(dir / "broken.yaml") << "scenario:\n  world: campus\n  durration_s: 5\n";
  r = run_livgo("simulate --config " + (dir / "broken.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "broken.yaml:3: key 'scenario.durration_s': unknown key")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));

  std::ofstream(dir / "syntax.yaml") << "scenario: [unclosed\n";
  r = run_livgo("simulate --config " + (dir / "syntax.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "syntax.yaml:")) << r.output;

  r = run_livgo("simulate --scenario open --duration 1 -o /proc/livgo_nope/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "/proc/livgo_nope")) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;

  r = run_livgo("simulate --scenario open");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// RTKLIB's own SPP (rnx2rtkp) on the simulated RINEX of the open field: within 5 m of the
// antenna's true position.
TEST(Simulate, Rnx2rtkpSppWithinFiveMetresInOpenSky) {
  if (!fs::exists("/usr/bin/rnx2rtkp")) GTEST_SKIP() << "rnx2rtkp (Debian rtklib) not installed";
  const fs::path dir = scratch("spp");
  const auto r = run_livgo("simulate --scenario open --duration 20 --seed 3 "
                           "--set scenario.lidar=false --set scenario.camera=false -o " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string pos = (dir / "spp.pos").string();
  // rnx2rtkp leaves ionosphere and troposphere uncorrected unless asked.
  const std::string conf = (dir / "spp.conf").string();
  std::ofstream(conf) << "pos1-ionoopt =brdc\npos1-tropopt =saas\npos1-elmask =10\n"
                         "out-timeform =tow\n";
  const std::string command = "/usr/bin/rnx2rtkp -p 0 -sys G,R,E,C -k " + conf + " -e -o " + pos + " " +
                              (dir / "gnss.obs").string() + " " + (dir / "gnss.nav").string() +
                              " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::string origin_line;
  const auto truth = read_tum(dir / "groundtruth.tum", &origin_line);
  const geo::EnuFrame enu(geo::Geodetic{31.03, 121.45, 5.0});
  const Eigen::Vector3d lever(0.10, 0.05, 0.35);
  std::ifstream in(pos);
  std::string line;
  int checked = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    int week;
    double tow, x, y, z;
    if (std::sscanf(line.c_str(), "%d %lf %lf %lf %lf", &week, &tow, &x, &y, &z) != 5) continue;
    const double t = week * 604800.0 + tow;
    // The ground truth pose at t (100 Hz grid; GNSS epochs fall on it).
    const auto it = std::min_element(truth.begin(), truth.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.t - t) < std::abs(b.t - t);
    });
    ASSERT_LT(std::abs(it->t - t), 1e-3);
    const Eigen::Vector3d antenna = it->p + it->q.toRotationMatrix() * lever;
    const double error = (enu.from_ecef({x, y, z}) - antenna).norm();
    worst = std::max(worst, error);
    ++checked;
  }
  EXPECT_GT(checked, 150);
  EXPECT_LT(worst, 5.0);
}

}  // namespace
}  // namespace livgo
