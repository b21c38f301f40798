// The scenario timeline must describe what really happened in the log.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "core/rtklib/rtklib_adapter.hpp"
#include "tests/cli/run_command.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;

struct Interval {
  double start, end;
};

std::vector<Interval> intervals(const YAML::Node& scenario, const std::string& event) {
  std::vector<Interval> out;
  for (const auto& i : scenario["timeline"])
    if (i["event"].as<std::string>() == event)
      out.push_back({i["start_s"].as<double>(), i["end_s"].as<double>()});
  return out;
}

double overlap(const std::vector<Interval>& a, const Interval& b) {
  double total = 0;
  for (const auto& i : a) total += std::max(0.0, std::min(i.end, b.end) - std::max(i.start, b.start));
  return total;
}

// Without the LiDAR (the slow part) unless `lidar`: lidar_degenerate comes from the scans.
fs::path simulate(const std::string& name, const std::string& arguments, bool lidar = false) {
  const fs::path dir = fs::temp_directory_path() / "livgo_timeline_test" / name;
  fs::remove_all(dir);
  const auto r = test::run_livgo("simulate " + arguments + (lidar ? "" : " --set scenario.lidar=false") +
                                 " --set scenario.camera=false -o " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

// A walk along the inside of the campus corridor (entered 12 m deep, so no sky is visible
// above the elevation mask through its open ends).
TEST(Timeline, CorridorIntervalsHoldAnOutageTheRinexConfirms) {
  const fs::path dir = simulate(
      "corridor", "--scenario campus --duration 20 --set trajectory.waypoints=[88,60,0,45,60,0] "
                  "--set trajectory.waypoint_dim=3 --set trajectory.loop=false",
      /*lidar=*/true);
  const YAML::Node scenario = YAML::LoadFile((dir / "scenario.yaml").string());
  const auto corridor = intervals(scenario, "corridor");
  ASSERT_EQ(corridor.size(), 1u);
  EXPECT_NEAR(corridor[0].start, 0.0, 1e-9);
  const auto outage = intervals(scenario, "gnss_outage");
  EXPECT_GT(overlap(outage, corridor[0]), 0.95 * (corridor[0].end - corridor[0].start));
  EXPECT_GT(overlap(intervals(scenario, "lidar_degenerate"), corridor[0]), 0.99 * (corridor[0].end - corridor[0].start));
  EXPECT_GT(overlap(intervals(scenario, "textureless"), corridor[0]), 0.99 * (corridor[0].end - corridor[0].start));

  // What the receiver logged during the outage: fewer than 4 satellites (usually none: the
  // epoch is then absent, and with no epoch at all there is no gnss.obs).
  const double start = scenario["truth"]["start_gpst_s"].as<double>();
  const auto in_outage = [&](double t) {
    for (const auto& i : outage)
      if (t >= i.start && t < i.end) return true;
    return false;
  };
  if (fs::exists(dir / "gnss.obs")) {
    for (const auto& epoch : rtk::read_rinex_obs((dir / "gnss.obs").string()).epochs) {
      const double t = static_cast<double>(epoch.t.ns()) * 1e-9 - start;
      if (!in_outage(t)) continue;
      std::set<std::string> sats;
      for (const auto& o : epoch.observations) sats.insert(o.sat.to_string());
      EXPECT_LT(sats.size(), 4u) << "t = " << t;
    }
  }
}

TEST(Timeline, StreetCanyonCausesNlos) {
  const fs::path dir = simulate(
      "canyon", "--scenario urban --duration 25 --set trajectory.waypoints=[150,400,0,750,400,0] "
                "--set trajectory.waypoint_dim=3 --set trajectory.loop=false");
  const YAML::Node scenario = YAML::LoadFile((dir / "scenario.yaml").string());
  const auto canyon = intervals(scenario, "street_canyon");
  ASSERT_FALSE(canyon.empty());
  EXPECT_GT(overlap(intervals(scenario, "gnss_nlos"), canyon[0]), 0.5 * (canyon[0].end - canyon[0].start));
  EXPECT_GT(overlap(intervals(scenario, "gnss_multipath"), canyon[0]), 0.5 * (canyon[0].end - canyon[0].start));
}

TEST(Timeline, OpenFieldIsDegenerateAndNeverBlocked) {
  const fs::path dir = simulate("open", "--scenario open --duration 10", /*lidar=*/true);
  const YAML::Node scenario = YAML::LoadFile((dir / "scenario.yaml").string());
  EXPECT_GT(overlap(intervals(scenario, "lidar_degenerate"), {0.0, 10.0}), 9.8);
  EXPECT_TRUE(intervals(scenario, "gnss_outage").empty());
  EXPECT_TRUE(intervals(scenario, "gnss_nlos").empty());
}

// The label comes from what the scans see, not from a region: walking north beside the east
// block's single facade (ground and one wall) is degenerate; the open square ringed by
// buildings is not.
TEST(Timeline, LidarDegenerateFollowsTheScansGeometry) {
  const fs::path facade = simulate(
      "facade", "--scenario campus --duration 6 --set trajectory.waypoints=[122.7,16,0,124.5,27,0] "
                "--set trajectory.waypoint_dim=3 --set trajectory.loop=false --set scenario.gnss=false",
      /*lidar=*/true);
  const YAML::Node beside = YAML::LoadFile((facade / "scenario.yaml").string());
  EXPECT_GT(overlap(intervals(beside, "lidar_degenerate"), {0.5, 6.0}), 5.0);
  EXPECT_TRUE(fs::exists(facade / "truth_lidar_geometry.csv"));

  const fs::path square = simulate(
      "square", "--scenario campus --duration 6 --set trajectory.waypoints=[0,0,0,8,0,0] "
                "--set trajectory.waypoint_dim=3 --set trajectory.loop=false --set scenario.gnss=false",
      /*lidar=*/true);
  const YAML::Node open_square = YAML::LoadFile((square / "scenario.yaml").string());
  EXPECT_LT(overlap(intervals(open_square, "lidar_degenerate"), {0.0, 6.0}), 0.1);
}

}  // namespace
}  // namespace livgo
