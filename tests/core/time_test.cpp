#include "core/time.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace livgo {
namespace {

constexpr int64_t kNs = Time::kNsPerSecond;
// 2017-01-01T00:00:00Z, the UTC midnight right after the last inserted leap second.
constexpr int64_t kUnix2017 = 1483228800;

TEST(TimeTest, BasicAccessorsAndArithmetic) {
  const Time t = Time::from_ns(1500 * kNs + 250);
  EXPECT_EQ(t.ns(), 1500 * kNs + 250);
  EXPECT_DOUBLE_EQ(t.seconds(), 1500.00000025);
  EXPECT_EQ(t.add_ns(-250).ns(), 1500 * kNs);
  EXPECT_EQ(t.add_seconds(0.5).ns(), 1500 * kNs + 500000250);
  EXPECT_EQ(t.add_seconds(-1500.00000025).ns(), 0);
  EXPECT_EQ(Time::from_seconds(-1.5).ns(), -1500000000);
  EXPECT_EQ(Time::from_seconds(1e-9).ns(), 1);
  EXPECT_EQ(Time::from_seconds(1.4e-9).ns(), 1);
  EXPECT_EQ(Time::from_seconds(1.6e-9).ns(), 2);
  EXPECT_DOUBLE_EQ(diff_seconds(t, Time()), 1500.00000025);
  EXPECT_DOUBLE_EQ(diff_seconds(Time(), t), -1500.00000025);
  EXPECT_EQ(diff_ns(t, Time::from_ns(250)), 1500 * kNs);
  EXPECT_EQ(Time().ns(), 0);

  static_assert(Time::from_ns(5).add_ns(2) == Time::from_ns(7), "constexpr arithmetic");
  EXPECT_TRUE(Time::from_ns(1) < Time::from_ns(2));
  EXPECT_TRUE(Time::from_ns(2) <= Time::from_ns(2));
  EXPECT_TRUE(Time::from_ns(3) > Time::from_ns(2));
  EXPECT_TRUE(Time::from_ns(2) >= Time::from_ns(2));
  EXPECT_TRUE(Time::from_ns(2) != Time::from_ns(3));
  EXPECT_FALSE(Time::from_ns(2) == Time::from_ns(3));
}

TEST(TimeTest, GpsEpochIsWeekZeroTowZero) {
  const WeekTow wt = Time().to_week_tow();
  EXPECT_EQ(wt.week, 0);
  EXPECT_EQ(wt.tow, 0.0);
  EXPECT_EQ(Time::from_week_tow(0, 0.0).ns(), 0);
  EXPECT_EQ(Time::from_utc_calendar(1980, 1, 6, 0, 0, 0.0).ns(), 0);
  EXPECT_EQ(Time::from_gpst_calendar(1980, 1, 6, 0, 0, 0.0).ns(), 0);
}

TEST(TimeTest, WeekTowRoundTrips) {
  const std::vector<std::pair<int, double>> cases = {
      {0, 0.0},         {0, 1.0},     {0, 604799.999},          {0, 604799.999999999}, {1, 0.0},
      {1316, 518400.0}, {1930, 18.0}, {2345, 123456.789012345}, {-1, 604799.5},        {-52, 3.25},
  };
  for (const auto& [week, tow] : cases) {
    const Time t = Time::from_week_tow(week, tow);
    const WeekTow wt = t.to_week_tow();
    EXPECT_EQ(wt.week, week) << week << " " << tow;
    EXPECT_NEAR(wt.tow, tow, 1e-9) << week << " " << tow;
    // Back again must be bit-exact in ns.
    EXPECT_EQ(Time::from_week_tow(wt.week, wt.tow).ns(), t.ns());
  }
  EXPECT_EQ(Time::from_week_tow(0, 604799.999).ns(), 604799999000000);
}

TEST(TimeTest, WeekTowNormalizesAndFloorsNegativeTimes) {
  const WeekTow wt = Time::from_ns(-1).to_week_tow();
  EXPECT_EQ(wt.week, -1);
  EXPECT_NEAR(wt.tow, 604799.999999999, 1e-9);
  EXPECT_LT(wt.tow, 604800.0);

  const WeekTow minus_one_week = Time::from_ns(-Time::kNsPerWeek).to_week_tow();
  EXPECT_EQ(minus_one_week.week, -1);
  EXPECT_EQ(minus_one_week.tow, 0.0);

  const WeekTow minus_half_second = Time::from_seconds(-0.5).to_week_tow();
  EXPECT_EQ(minus_half_second.week, -1);
  EXPECT_DOUBLE_EQ(minus_half_second.tow, 604799.5);

  // tow outside [0, 604800) is just an offset from the start of the week.
  EXPECT_EQ(Time::from_week_tow(10, 604800.0), Time::from_week_tow(11, 0.0));
  EXPECT_EQ(Time::from_week_tow(10, -1.0), Time::from_week_tow(9, 604799.0));
}

TEST(TimeTest, KnownWeekTowValues) {
  const WeekTow new_year_2017 = Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.0).to_week_tow();
  EXPECT_EQ(new_year_2017.week, 1930);
  EXPECT_EQ(new_year_2017.tow, 18.0);

  const WeekTow april_2005 = Time::from_gpst_calendar(2005, 4, 2, 0, 0, 0.0).to_week_tow();
  EXPECT_EQ(april_2005.week, 1316);
  EXPECT_EQ(april_2005.tow, 518400.0);
  EXPECT_EQ(Time::from_week_tow(1316, 518400.0).to_iso_gpst(), "2005-04-02T00:00:00.000000000");
  // GPS-UTC was 13 s in 2005.
  EXPECT_EQ(Time::from_week_tow(1316, 518400.0).to_iso_utc(), "2005-04-01T23:59:47.000000000Z");

  // GPS week 1024 (first rollover) started 1999-08-22 00:00:00 GPST.
  EXPECT_EQ(Time::from_gpst_calendar(1999, 8, 22, 0, 0, 0.0), Time::from_week_tow(1024, 0.0));
  // Week 2048 (second rollover) started 2019-04-07 00:00:00 GPST.
  EXPECT_EQ(Time::from_gpst_calendar(2019, 4, 7, 0, 0, 0.0), Time::from_week_tow(2048, 0.0));
}

TEST(TimeTest, LeapSecondValues) {
  EXPECT_EQ(Time::leap_seconds_at_utc(0), 0);
  EXPECT_EQ(Time::leap_seconds_at_utc(Time::kGpsEpochUnixSeconds * kNs), 0);
  // The first leap second after the GPS epoch.
  const int64_t unix_1981_07_01 = Time::from_utc_calendar(1981, 7, 1, 0, 0, 0.0).to_utc_ns();
  EXPECT_EQ(Time::leap_seconds_at_utc(unix_1981_07_01 - 1), 0);
  EXPECT_EQ(Time::leap_seconds_at_utc(unix_1981_07_01), 1);

  EXPECT_EQ(Time::from_utc_calendar(2005, 6, 1, 12, 0, 0.0).leap_seconds(), 13);
  EXPECT_EQ(Time::from_utc_calendar(2016, 6, 1, 12, 0, 0.0).leap_seconds(), 17);
  EXPECT_EQ(Time::from_utc_calendar(2016, 12, 31, 23, 59, 59.999).leap_seconds(), 17);
  EXPECT_EQ(Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.0).leap_seconds(), 18);
  EXPECT_EQ(Time::from_utc_calendar(2024, 3, 1, 0, 0, 0.0).leap_seconds(), 18);
  EXPECT_EQ(Time::leap_seconds_at_utc(kUnix2017 * kNs - 1), 17);
  EXPECT_EQ(Time::leap_seconds_at_utc(kUnix2017 * kNs), 18);
  EXPECT_EQ(Time::from_seconds(-1e6).leap_seconds(), 0);
}

TEST(TimeTest, UtcRoundTripAcrossLeapSecondEvery100ms) {
  const int64_t start = (kUnix2017 - 2) * kNs;  // 2016-12-31T23:59:58Z
  const int64_t end = (kUnix2017 + 2) * kNs;    // 2017-01-01T00:00:02Z
  const int64_t step = 100000000;
  Time previous = Time::from_ns(INT64_MIN);
  for (int64_t unix_ns = start; unix_ns <= end; unix_ns += step) {
    const Time t = Time::from_utc_ns(unix_ns);
    EXPECT_EQ(t.to_utc_ns(), unix_ns) << unix_ns;
    EXPECT_FALSE(t.in_leap_second()) << unix_ns;
    EXPECT_GT(t, previous);
    previous = t;
  }
  // The inserted second makes 23:59:59Z -> 00:00:00Z last 2 s of GPS time.
  EXPECT_EQ(diff_ns(Time::from_utc_ns(kUnix2017 * kNs), Time::from_utc_ns((kUnix2017 - 1) * kNs)),
            2 * kNs);
}

TEST(TimeTest, GpsRoundTripAcrossLeapSecondEvery100ms) {
  // GPS instant of 2016-12-31T23:59:60.0Z: 23:59:59Z + 1 s, with GPS-UTC = 17 s before it.
  const Time leap_start = Time::from_utc_ns((kUnix2017 - 1) * kNs).add_ns(kNs);
  const Time leap_end = leap_start.add_ns(kNs);  // 2017-01-01T00:00:00Z
  EXPECT_EQ(leap_end, Time::from_utc_ns(kUnix2017 * kNs));
  for (Time t = leap_start.add_seconds(-2.0); t <= leap_end.add_seconds(2.0);
       t = t.add_ns(100000000)) {
    const bool inside = t >= leap_start && t < leap_end;
    EXPECT_EQ(t.in_leap_second(), inside) << t.ns();
    const Time back = Time::from_utc_ns(t.to_utc_ns());
    // Documented choice: 23:59:60.x maps to the Unix value of 00:00:00.x.
    EXPECT_EQ(back.ns(), inside ? t.ns() + kNs : t.ns()) << t.ns();
    EXPECT_EQ(t.leap_seconds(), t < leap_end ? 17 : 18) << t.ns();
  }
  EXPECT_EQ(leap_start.to_utc_ns(), kUnix2017 * kNs);
  EXPECT_EQ(leap_start.add_ns(-1).to_utc_ns(), kUnix2017 * kNs - 1);
}

TEST(TimeTest, UtcRoundTripOverManyInstants) {
  // Span all table entries, with an odd step so that many offsets within a second are hit.
  const int64_t step = 86400LL * 97 * kNs + 123456789;
  for (int64_t unix_ns = 0; unix_ns < 2000000000LL * kNs; unix_ns += step) {
    EXPECT_EQ(Time::from_utc_ns(unix_ns).to_utc_ns(), unix_ns);
  }
}

TEST(TimeTest, LeapSecondCalendarInputAndPrinting) {
  const Time leap = Time::from_utc_calendar(2016, 12, 31, 23, 59, 60.5);
  EXPECT_TRUE(leap.in_leap_second());
  EXPECT_EQ(leap.to_iso_utc(), "2016-12-31T23:59:60.500000000Z");
  // 0.5 s before 2017-01-01T00:00:18 GPST, the first instant of week 1930.
  EXPECT_EQ(leap.to_week_tow().week, 1930);
  EXPECT_EQ(leap.to_week_tow().tow, 17.5);
  EXPECT_EQ(diff_ns(Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.0), leap), kNs / 2);
  EXPECT_EQ(Time::from_utc_calendar(2016, 12, 31, 23, 59, 59.0).to_iso_utc(),
            "2016-12-31T23:59:59.000000000Z");
  EXPECT_EQ(Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.0).to_iso_utc(),
            "2017-01-01T00:00:00.000000000Z");
  // The 2015-06-30 leap second, too.
  EXPECT_EQ(Time::from_utc_calendar(2015, 6, 30, 23, 59, 60.0).to_iso_utc(),
            "2015-06-30T23:59:60.000000000Z");
}

TEST(TimeTest, IsoPrinting) {
  EXPECT_EQ(Time().to_iso_utc(), "1980-01-06T00:00:00.000000000Z");
  EXPECT_EQ(Time().to_iso_gpst(), "1980-01-06T00:00:00.000000000");
  EXPECT_EQ(Time::from_ns(-1).to_iso_utc(), "1980-01-05T23:59:59.999999999Z");
  EXPECT_EQ(Time::from_utc_ns(0).to_iso_utc(), "1970-01-01T00:00:00.000000000Z");

  const Time t = Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.0);
  EXPECT_EQ(t.to_iso_utc(), "2017-01-01T00:00:00.000000000Z");
  EXPECT_EQ(t.to_iso_gpst(), "2017-01-01T00:00:18.000000000");

  const Time leap_day = Time::from_utc_calendar(2020, 2, 29, 13, 45, 6.123456789);
  EXPECT_EQ(leap_day.to_iso_utc(), "2020-02-29T13:45:06.123456789Z");
  EXPECT_EQ(leap_day.add_seconds(-6.123456789 - 45 * 60 - 13 * 3600 - 86400).to_iso_utc(),
            "2020-02-28T00:00:00.000000000Z");
  EXPECT_EQ(Time::from_utc_calendar(2000, 12, 31, 23, 59, 59.999999999).to_iso_utc(),
            "2000-12-31T23:59:59.999999999Z");
  // Out-of-range month/day roll over.
  EXPECT_EQ(Time::from_utc_calendar(2019, 13, 32, 0, 0, 0.0).to_iso_utc(),
            "2020-02-01T00:00:00.000000000Z");
  EXPECT_EQ(Time::from_gpst_calendar(2021, 3, 0, 0, 0, 0.0).to_iso_gpst(),
            "2021-02-28T00:00:00.000000000");
}

TEST(TimeTest, CalendarRoundTripsEveryDay) {
  // Every day from 1970 to 2100 exercises days_from_civil/civil_from_days both ways.
  for (int64_t day = 0; day < 47482; ++day) {
    const Time t = Time::from_gpst_unix(day * Time::kSecondsPerDay + 43200, 0.0);
    const std::string iso = t.to_iso_gpst();
    const int year = std::stoi(iso.substr(0, 4));
    const int month = std::stoi(iso.substr(5, 2));
    const int dom = std::stoi(iso.substr(8, 2));
    ASSERT_EQ(Time::from_gpst_calendar(year, month, dom, 12, 0, 0.0), t) << iso;
  }
}

TEST(TimeTest, GpstUnixConvention) {
  int64_t sec = 0;
  double frac = -1.0;
  Time().to_gpst_unix(sec, frac);
  EXPECT_EQ(sec, Time::kGpsEpochUnixSeconds);
  EXPECT_EQ(frac, 0.0);

  const Time t = Time::from_gpst_unix(1483228818, 0.25);
  EXPECT_EQ(t, Time::from_week_tow(1930, 18.25));
  t.to_gpst_unix(sec, frac);
  EXPECT_EQ(sec, 1483228818);
  EXPECT_EQ(frac, 0.25);
}

TEST(TimeTest, GpstUnixNormalizesFractionIntoUnitInterval) {
  struct Case {
    int64_t sec;
    double frac;
    int64_t expected_sec;
    double expected_frac;
  };
  const std::vector<Case> cases = {
      {1000000000, -0.25, 999999999, 0.75},
      {1000000000, -1.75, 999999998, 0.25},
      {1000000000, 2.5, 1000000002, 0.5},
      {1000000000, 0.999999999, 1000000000, 0.999999999},
      {1000000000, -1e-9, 999999999, 0.999999999},
      {100, -0.5, 99, 0.5},  // before the GPS epoch, negative ns
      {-5, -0.125, -6, 0.875},
  };
  for (const Case& c : cases) {
    const Time t = Time::from_gpst_unix(c.sec, c.frac);
    int64_t sec = 0;
    double frac = 0.0;
    t.to_gpst_unix(sec, frac);
    EXPECT_EQ(sec, c.expected_sec) << c.sec << " " << c.frac;
    EXPECT_NEAR(frac, c.expected_frac, 1e-12) << c.sec << " " << c.frac;
    EXPECT_GE(frac, 0.0);
    EXPECT_LT(frac, 1.0);
    EXPECT_EQ(Time::from_gpst_unix(sec, frac), t);
  }
  // Every ns offset class near a negative second boundary.
  for (int64_t ns = -3 * kNs; ns <= 3 * kNs; ns += 99999999) {
    const Time t = Time::from_ns(ns);
    int64_t sec = 0;
    double frac = 0.0;
    t.to_gpst_unix(sec, frac);
    EXPECT_GE(frac, 0.0);
    EXPECT_LT(frac, 1.0);
    EXPECT_EQ(Time::from_gpst_unix(sec, frac), t);
  }
}

}  // namespace
}  // namespace livgo

namespace livgo {
namespace {

TEST(TimeParse, IsoUtcAndGpst) {
  EXPECT_EQ(Time::parse_iso("2017-01-01T00:00:00Z"), Time::from_utc_calendar(2017, 1, 1, 0, 0, 0));
  EXPECT_EQ(Time::parse_iso("2017-01-01 00:00:00.5"),
            Time::from_utc_calendar(2017, 1, 1, 0, 0, 0.5));
  EXPECT_EQ(Time::parse_iso("2005-04-02T00:00:00", true), Time::from_week_tow(1316, 518400));
  for (const char* bad : {"", "2017-01-01", "2017-13-01T00:00:00Z", "2017-01-01T00:00:00Zx",
                          "2005-04-02T00:00:00Z" /* no Z in GPST */})
    EXPECT_FALSE(Time::parse_iso(bad, std::string(bad).find("2005") == 0)) << bad;
}

}  // namespace
}  // namespace livgo
