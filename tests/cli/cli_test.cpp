#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/cli/run_command.hpp"
#include "tests/test_data.hpp"

namespace livgo {
namespace {

using test::run_livgo;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string temp_file(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::temp_directory_path() / "livgo_cli_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << content;
  return path;
}

TEST(Cli, HelpListsSubcommands) {
  const auto r = run_livgo("--help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* command : {"config", "time", "gnss"}) EXPECT_TRUE(contains(r.output, command));
}

TEST(Cli, Version) {
  const auto r = run_livgo("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "livgo 0.")) << r.output;
}

TEST(Cli, UnknownCommandIsUsageError) {
  const auto r = run_livgo("nosuch");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "usage: livgo")) << r.output;
}

TEST(Cli, NoCommandIsUsageError) {
  const auto r = run_livgo("");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "usage: livgo")) << r.output;
}

TEST(Cli, BadOptionOfSubcommandIsUsageError) {
  const auto r = run_livgo("time --no-such-flag");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "usage: livgo time")) << r.output;
}

TEST(Cli, ConfigCheckReportsMisspeltKeyWithLine) {
  const auto path = temp_file("misspelt.yaml", "log:\n  levl: debug\n");
  const auto r = run_livgo("config check --config " + path);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, path + ":2: key 'log.levl': unknown key")) << r.output;
  EXPECT_FALSE(contains(r.output, "terminate")) << r.output;
}

TEST(Cli, ConfigShowAppliesOverrides) {
  const auto path = temp_file("ok.yaml", "log:\n  level: warn\n");
  auto r = run_livgo("config show --config " + path);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "level: warn")) << r.output;
  r = run_livgo("config show --config " + path + " --set log.level=debug");
  EXPECT_TRUE(contains(r.output, "level: debug")) << r.output;
  r = run_livgo("config show --set log.level=loud");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "loud")) << r.output;
}

TEST(Cli, MissingFileIsOneLineExit1) {
  const auto r = run_livgo("gnss summary /nonexistent/x.obs");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "livgo: /nonexistent/x.obs: cannot open file\n");
}

TEST(Cli, TimeConversions) {
  auto r = run_livgo("time 2017-01-01T00:00:00Z");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "1930")) << r.output;
  EXPECT_TRUE(contains(r.output, "18")) << r.output;
  r = run_livgo("time --week 1316 --tow 518400");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "2005-04-02T00:00:00")) << r.output;
  r = run_livgo("time not-a-time");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(Cli, GnssSummaryOnGeonet) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const auto r =
      run_livgo("gnss summary " + test::shared_data("gnss/geonet_0759_static/07590920.05o"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "epochs      120")) << r.output;
}

}  // namespace
}  // namespace livgo
