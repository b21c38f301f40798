// `livgo gnss solve` end to end: real RINEX in, a CSV out; broken inputs named, nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/cli/run_command.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kGeonet = std::string(LIVGO_SHARED_DATA_DIR) + "/gnss/geonet_0759_static/";

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(GnssSolveCli, GeonetFilterWritesOneRowPerEpoch) {
  if (!fs::exists(kGeonet + "07590920.05o")) GTEST_SKIP() << "no ../shared/data (GEONET)";
  const fs::path dir = fresh_dir("livgo_gnss_solve_cli");
  const fs::path out = dir / "solution.csv";
  const auto r = livgo::test::run_livgo("gnss solve --obs " + kGeonet + "07590920.05o --nav " +
                                        kGeonet + "07590920.05n --mode filter -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("week,tow_s,ecef_x_m,ecef_y_m,ecef_z_m,lat_deg,lon_deg,h_m", 0), 0u);
  int rows = 0;
  double x = 0.0;
  while (std::getline(in, line)) {
    ++rows;
    std::stringstream s(line);
    std::string field;
    for (int i = 0; i < 3; ++i) std::getline(s, field, ',');
    x = std::stod(field);
  }
  EXPECT_EQ(rows, 120);
  // The surveyed marker's ECEF x is -3976219.5082 m.
  EXPECT_NEAR(x, -3976219.5082, 3.0);
}

TEST(GnssSolveCli, MissingObservationFileIsNamedAndNothingIsWritten) {
  const fs::path dir = fresh_dir("livgo_gnss_solve_cli_missing");
  const fs::path out = dir / "solution.csv";
  const auto r = livgo::test::run_livgo("gnss solve --obs " + (dir / "none.obs").string() +
                                        " --nav " + (dir / "none.nav").string() + " -o " +
                                        out.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("none"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(GnssSolveCli, LevelledIonosphereSaysWhatItLevelled) {
  const std::string septentrio = std::string(LIVGO_SHARED_DATA_DIR) + "/gnss/septentrio_static/";
  if (!fs::exists(septentrio + "rover.obs") || !fs::exists(kGeonet + "07590920.05o")) {
    GTEST_SKIP() << "no ../shared/data (Septentrio, GEONET)";
  }
  const fs::path dir = fresh_dir("livgo_gnss_solve_cli_levelled");
  auto r = livgo::test::run_livgo("gnss solve --obs " + septentrio + "rover.obs --nav " +
                                  septentrio + "base.nav --levelled-ionosphere -o " +
                                  (dir / "a.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("single-frequency pseudoranges, ionosphere levelled over"),
            std::string::npos)
      << r.output;
  // GEONET's 30 s epochs: every epoch is a gap, so nothing is levelled, and it says so.
  r = livgo::test::run_livgo("gnss solve --obs " + kGeonet + "07590920.05o --nav " + kGeonet +
                             "07590920.05n --levelled-ionosphere -o " + (dir / "b.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("levelled over 0 arcs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the broadcast ionosphere was used"), std::string::npos) << r.output;
  r = livgo::test::run_livgo("gnss solve --obs a --nav b --levelled-ionosphere --iono-free -o x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(GnssSolveCli, UnknownModeIsAUsageError) {
  const auto r = livgo::test::run_livgo("gnss solve --obs a --nav b --mode rtk -o x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
