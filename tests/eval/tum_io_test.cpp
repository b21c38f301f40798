#include "eval/tum_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace livgo::eval {
namespace {

Trajectory parse(const std::string& text) {
  std::istringstream in(text);
  return parse_tum(in, "test.tum");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TumIo, ReadsPosesCommentsAndOrigin) {
  const Trajectory t = parse(
      "# livgo enu origin: 31.025600000 121.442000000 12.5000\n"
      "# time x y z qx qy qz qw\n"
      "\n"
      "1400000000.000000001 1 2 3 0 0 0 1\n"
      "  1400000000.1\t4 5 6 0 0 0 2\n");
  ASSERT_EQ(t.poses.size(), 2u);
  ASSERT_TRUE(t.enu_origin.has_value());
  EXPECT_DOUBLE_EQ(t.enu_origin->latitude_deg, 31.0256);
  EXPECT_DOUBLE_EQ(t.enu_origin->longitude_deg, 121.442);
  EXPECT_DOUBLE_EQ(t.enu_origin->height_m, 12.5);
  // The last ns digit survives, which a double at 1.4e9 s could not hold.
  EXPECT_EQ(t.poses[0].time.ns(), 1400000000000000001LL);
  EXPECT_EQ(t.poses[1].time.ns(), 1400000000100000000LL);
  EXPECT_EQ(t.poses[1].position, Eigen::Vector3d(4, 5, 6));
  EXPECT_DOUBLE_EQ(t.poses[1].orientation.w(), 1.0);  // normalised
}

TEST(TumIo, TumOrderIsXyzw) {
  const Trajectory t = parse("1 0 0 0 0 0 1 0\n");  // 180 deg about z
  EXPECT_DOUBLE_EQ(t.poses[0].orientation.z(), 1.0);
  EXPECT_DOUBLE_EQ(t.poses[0].orientation.w(), 0.0);
}

TEST(TumIo, ExponentTimesAreAccepted) {
  EXPECT_EQ(parse("1.5e3 0 0 0 0 0 0 1\n").poses[0].time.ns(), 1500000000000LL);
}

TEST(TumIo, NoOriginWhenNotDeclared) { EXPECT_FALSE(parse("1 0 0 0 0 0 0 1\n").enu_origin); }

TEST(TumIo, MalformedLinesNameFileAndLine) {
  EXPECT_EQ(error_of("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"),
            "test.tum:3: expected 8 fields 't x y z qx qy qz qw', found 7");
  EXPECT_EQ(error_of("1 0 0 abc 0 0 0 1\n"), "test.tum:1: field 4 'abc' is not a finite number");
  EXPECT_EQ(error_of("1 0 0 nan 0 0 0 1\n"), "test.tum:1: field 4 'nan' is not a finite number");
  EXPECT_EQ(error_of("x1 0 0 0 0 0 0 1\n"), "test.tum:1: time 'x1' is not a number");
  EXPECT_EQ(error_of("99999999999999999999 0 0 0 0 0 0 1\n"),
            "test.tum:1: time '99999999999999999999' is not a number");
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 0\n"), "test.tum:1: quaternion has zero length");
  EXPECT_NE(error_of("# livgo enu origin: 31.0 abc 1\n1 0 0 0 0 0 0 1\n")
                .find("test.tum:1: malformed origin comment"),
            std::string::npos);
}

TEST(TumIo, NonIncreasingTimesNameTheLine) {
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n\n1.0 0 0 0 0 0 0 1\n"),
            "test.tum:3: time 1.000000000 is not after the previous pose's (line 1)");
  EXPECT_EQ(error_of("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"),
            "test.tum:2: time 1.000000000 is not after the previous pose's (line 1)");
}

TEST(TumIo, EmptyOrMissingFileIsAnError) {
  EXPECT_EQ(error_of("# only a comment\n"), "test.tum: no pose in the file");
  EXPECT_THROW(read_tum("/nonexistent/livgo/gt.tum"), InputError);
}

TEST(TumIo, WriteThenReadRoundTrips) {
  Trajectory t;
  t.enu_origin = geo::Geodetic{31.0256, 121.442, 12.5};
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.time = Time::from_ns(1400000000123456789LL + i * 10'000'000LL);
    p.position = Eigen::Vector3d(0.1 * i, -2.0 * i, 3.25);
    p.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized()));
    t.poses.push_back(p);
  }
  const auto path = (std::filesystem::temp_directory_path() / "livgo_tum_io_test.tum").string();
  write_tum(path, t);
  const Trajectory back = read_tum(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.poses.size(), t.poses.size());
  ASSERT_TRUE(back.enu_origin);
  EXPECT_DOUBLE_EQ(back.enu_origin->longitude_deg, 121.442);
  for (size_t i = 0; i < t.poses.size(); ++i) {
    EXPECT_EQ(back.poses[i].time, t.poses[i].time);
    EXPECT_LT((back.poses[i].position - t.poses[i].position).norm(), 1e-9);
    EXPECT_LT(back.poses[i].orientation.angularDistance(t.poses[i].orientation), 1e-11);
  }
}

}  // namespace
}  // namespace livgo::eval
