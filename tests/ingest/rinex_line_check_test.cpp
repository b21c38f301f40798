// The RINEX observation line check: clean files (the real recordings, our own writer) give no
// problem; damaged fields, epoch lines, satellite lists and cut epochs are found with their
// line, and the observations on them are dropped from what the source delivers.
#include "ingest/rinex_line_check.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "core/rtklib/rinex_writer.hpp"
#include "ingest/rinex_source.hpp"
#include "tests/ingest/ingest_test_util.hpp"
#include "tests/test_data.hpp"

namespace livgo::ingest {
namespace {

std::vector<RinexLineProblem> check_file(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  return check_rinex_obs_lines(in);
}

std::vector<RinexLineProblem> check_text(const std::string& text) {
  std::istringstream in(text);
  return check_rinex_obs_lines(in);
}

TEST(RinexLineCheck, RealRecordingsAreClean) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  for (const char* f : {"gnss/septentrio_static/rover.obs", "gnss/septentrio_static/base.obs",
                        "gnss/geonet_0759_static/07590920.05o",
                        "gnss/geonet_0759_static/30400920.05o"}) {
    const auto problems = check_file(livgo::test::shared_data(f));
    EXPECT_TRUE(problems.empty()) << f << ": line " << problems.front().line << ": "
                                  << problems.front().what;
  }
}

using test::small_obs_file;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::size_t line_of(const std::string& text, std::size_t at) {
  return static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n')) + 1;
}

TEST(RinexLineCheck, DamagedFieldDropsThatSatelliteOfThatEpoch) {
  const auto dir = test::fresh_dir("rinex_line_check");
  const std::string path = (dir / "damaged.obs").string();
  rtk::write_rinex_obs(path, small_obs_file(4));
  std::string text = slurp(path);
  EXPECT_TRUE(check_text(text).empty());
  // The third epoch's GPS pseudorange "  21234569.125" gets a damaged digit.
  const std::size_t at = text.find("21234569.125");
  ASSERT_NE(at, std::string::npos);
  text[at + 4] = '?';
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;

  const auto problems = check_text(text);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].line, line_of(text, at));
  EXPECT_EQ(problems[0].what, "malformed observation field");
  ASSERT_TRUE(problems[0].sat);
  EXPECT_EQ(problems[0].sat->to_string(), "G05");
  ASSERT_TRUE(problems[0].epoch);
  EXPECT_EQ(*problems[0].epoch, Time::from_gpst_calendar(2024, 6, 24, 8, 20, 20.0));

  RinexObsSource source(path);
  const auto epochs = test::all_of<GnssEpoch>(test::read_all(source));
  ASSERT_EQ(epochs.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    bool has_gps = false;
    for (const auto& o : epochs[k].observations) has_gps |= o.sat.system == GnssSystem::gps;
    EXPECT_EQ(has_gps, k != 2) << k;  // only that epoch's G05 is gone, never read as 2123 m
    for (const auto& o : epochs[k].observations) EXPECT_GT(o.pseudorange_m, 2e7);
  }
  ASSERT_EQ(source.summary().errors.size(), 1u);
  const std::string& error = source.summary().errors[0];
  EXPECT_NE(error.find(path + ":" + std::to_string(line_of(text, at))), std::string::npos) << error;
  EXPECT_NE(error.find("observations on them dropped"), std::string::npos) << error;
  EXPECT_EQ(source.summary().topics.begin()->second.removed.at("malformed observation field"), 1u);
}

TEST(RinexLineCheck, CutEpochsExtraFieldsAndStrayLinesAreReported) {
  const auto dir = test::fresh_dir("rinex_line_check_cut");
  const std::string path = (dir / "cut.obs").string();
  rtk::write_rinex_obs(path, small_obs_file(3));
  const std::string text = slurp(path);
  // The second epoch loses its last satellite line.
  std::size_t second = text.find("\n>", text.find("\n>") + 1);
  const std::size_t third = text.find("\n>", second + 1);
  const std::size_t last_line = text.rfind('\n', third - 1);
  std::string cut = text.substr(0, last_line) + text.substr(third);
  const auto problems = check_text(cut);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].what.find("announces 2 satellites, 1 lines follow"), std::string::npos)
      << problems[0].what;
  // A field too many on a line, and text between epochs.
  std::string extra = text;
  const std::size_t eol = extra.find('\n', extra.find("\nG05") + 1);
  extra.insert(eol, "    12345678.000");
  extra.insert(extra.find("\n>", extra.find("\n>") + 1) + 1, "stray words\n");
  const auto more = check_text(extra);
  ASSERT_EQ(more.size(), 2u);
  EXPECT_EQ(more[0].what, "malformed observation field");
  EXPECT_EQ(more[1].what, "line outside any epoch");
}

// RINEX 2.10 in GEONET's layout: 4 types, GPS satellites without the system letter.
const char* kRinex2 =
    "     2.10           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
    "     4    L1    C1    L2    P2                              # / TYPES OF OBSERV\n"
    "                                                            END OF HEADER\n"
    " 05  4  2  0  0  0.0000000  0  2G 3G 7\n"
    "  55923622.160    24767686.375    43647388.2424   24767684.8224\n"
    "   -691177.898    24361933.475     -537007.1404   24361930.5994\n"
    " 05  4  2  0  0 30.0000000  0  2G 3G 7\n"
    "  56072048.441    24795930.671    43763044.9694   24795930.1344\n"
    "   -701908.445    24359892.126     -545368.5974   24359888.4314\n";

TEST(RinexLineCheck, Rinex2LayoutDamagedFieldAndEpochLine) {
  EXPECT_TRUE(check_text(kRinex2).empty());
  std::string damaged = kRinex2;
  damaged.replace(damaged.find("24359892.126"), 12, "243598X2.126");
  const auto problems = check_text(damaged);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].line, 9u);
  ASSERT_TRUE(problems[0].sat);
  EXPECT_EQ(problems[0].sat->to_string(), "G07");
  EXPECT_EQ(*problems[0].epoch, Time::from_gpst_calendar(2005, 4, 2, 0, 0, 30.0));

  std::string epoch_line = kRinex2;
  epoch_line.replace(epoch_line.find(" 05  4  2  0  0 30"), 18, " 05 14  2  0  0 30");
  const auto bad_epoch = check_text(epoch_line);
  ASSERT_EQ(bad_epoch.size(), 1u);  // one report for the epoch and its orphaned data lines
  EXPECT_EQ(bad_epoch[0].line, 7u);
  EXPECT_EQ(bad_epoch[0].what, "malformed epoch line");
  EXPECT_FALSE(bad_epoch[0].epoch);

  std::string list = kRinex2;
  list.replace(list.find("2G 3G 7"), 7, "2G 3GX7");
  const auto bad_list = check_text(list);
  ASSERT_EQ(bad_list.size(), 1u);
  EXPECT_EQ(bad_list[0].what, "malformed satellite list");
}

TEST(RinexLineCheck, GarbageNeverThrows) {
  EXPECT_NO_THROW(check_text(""));
  EXPECT_NO_THROW(check_text("     3.04           OBSERVATION DATA\n"));
  std::string noise(5000, '\0');
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<char>((i * 131) % 256);
  EXPECT_NO_THROW(check_text(std::string(kRinex2) + noise));
  EXPECT_NO_THROW(check_text("     3.04           OBSERVATION DATA    M                   RINEX "
                             "VERSION / TYPE\n                                                    "
                             "        END OF HEADER\n> 2024 06 24 08 20 18.0000000  0999\n"));
}

}  // namespace
}  // namespace livgo::ingest
