// The degeneracy figures on the campus world, as the suite computes them (run_lio):
// a 75 s walk past the east block's single facade, up the structured approach and 22 s into
// the plain corridor. Mode B must cover the corridor and stay off the structured time; the
// timeline's lidar_degenerate comes from the scans' own geometry (the facade leg is labelled
// there, and so not structured).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "eval/suite_runs.hpp"
#include "tests/cli/run_command.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;

TEST(LioDegeneracy, CampusCorridorIsModeBAndStructuredTimeIsNot) {
  const fs::path dir = fs::temp_directory_path() / "livgo_lio_degeneracy_test";
  fs::remove_all(dir);
  const auto sim = test::run_livgo(
      "simulate --scenario campus --duration 75 --set scenario.camera=false "
      "--set scenario.gnss=false --set trajectory.waypoint_dim=3 --set trajectory.loop=false "
      "--set trajectory.waypoints=[120,0,0,125,30,0,110,60,0,100,60,0,60,60,0] -o " +
      (dir / "log").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  fs::create_directories(dir / "lio");
  const eval::RunOutput run = eval::run_lio({(dir / "log").string(), (dir / "lio").string()});
  std::map<std::string, double> figures(run.figures.begin(), run.figures.end());
  ASSERT_TRUE(figures.count("degenerate_fraction_corridor"));
  ASSERT_TRUE(figures.count("degenerate_fraction_structured"));
  // The issue: at least 90 % of the corridor, at most 10 % of the structured outdoor time.
  EXPECT_GE(figures["degenerate_fraction_corridor"], 0.9);
  EXPECT_LE(figures["degenerate_fraction_structured"], 0.1);
  EXPECT_GT(figures["frames_ok"], 600);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace livgo
