#include "core/time.hpp"

#include <cstdio>

#include <cmath>
#include <cstdio>
#include <iterator>

namespace livgo {
namespace {

constexpr int64_t kNs = Time::kNsPerSecond;

// Floor division/modulo: C++ '/' truncates toward zero, which is wrong for negative times.
constexpr int64_t floor_div(int64_t a, int64_t b) {
  const int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}
constexpr int64_t floor_mod(int64_t a, int64_t b) { return a - floor_div(a, b) * b; }

// Days since 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's days_from_civil).
// Month is normalized into 1..12 and the day is added linearly, so out-of-range values roll over.
constexpr int64_t days_from_civil(int64_t year, int64_t month, int64_t day) {
  year += floor_div(month - 1, 12);
  const int64_t m = floor_mod(month - 1, 12) + 1;
  const int64_t y = m <= 2 ? year - 1 : year;
  const int64_t era = floor_div(y, 400);
  const int64_t year_of_era = y - era * 400;                            // [0, 399]
  const int64_t day_of_year = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5;  // [0, 365]
  const int64_t day_of_era =
      year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;  // [0, 146096]
  return era * 146097 + day_of_era - 719468 + (day - 1);
}

struct CivilDate {
  int64_t year;
  int month;
  int day;
};

// Inverse of days_from_civil (Howard Hinnant's civil_from_days).
constexpr CivilDate civil_from_days(int64_t days_since_unix_epoch) {
  const int64_t z = days_since_unix_epoch + 719468;
  const int64_t era = floor_div(z, 146097);
  const int64_t day_of_era = z - era * 146097;  // [0, 146096]
  const int64_t year_of_era =
      (day_of_era - day_of_era / 1460 + day_of_era / 36524 - day_of_era / 146096) / 365;
  const int64_t day_of_year =
      day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);  // [0, 365]
  const int64_t mp = (5 * day_of_year + 2) / 153;                              // [0, 11]
  const int day = static_cast<int>(day_of_year - (153 * mp + 2) / 5 + 1);
  const int month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  return {year_of_era + era * 400 + (month <= 2 ? 1 : 0), month, day};
}

static_assert(days_from_civil(1970, 1, 1) == 0, "days_from_civil epoch");
static_assert(days_from_civil(1980, 1, 6) * Time::kSecondsPerDay == Time::kGpsEpochUnixSeconds,
              "GPS epoch constant");

struct LeapSecond {
  int64_t utc_unix_s;  // UTC midnight at which the new offset starts (after the 23:59:60)
  int gps_minus_utc_s;
};

constexpr int64_t utc_midnight(int year, int month, int day) {
  return days_from_civil(year, month, day) * Time::kSecondsPerDay;
}

// Every leap second inserted after the GPS epoch (IERS Bulletin C), with GPS-UTC from then on.
constexpr LeapSecond kLeapSeconds[] = {
    {utc_midnight(1981, 7, 1), 1},  {utc_midnight(1982, 7, 1), 2},  {utc_midnight(1983, 7, 1), 3},
    {utc_midnight(1985, 7, 1), 4},  {utc_midnight(1988, 1, 1), 5},  {utc_midnight(1990, 1, 1), 6},
    {utc_midnight(1991, 1, 1), 7},  {utc_midnight(1992, 7, 1), 8},  {utc_midnight(1993, 7, 1), 9},
    {utc_midnight(1994, 7, 1), 10}, {utc_midnight(1996, 1, 1), 11}, {utc_midnight(1997, 7, 1), 12},
    {utc_midnight(1999, 1, 1), 13}, {utc_midnight(2006, 1, 1), 14}, {utc_midnight(2009, 1, 1), 15},
    {utc_midnight(2012, 7, 1), 16}, {utc_midnight(2015, 7, 1), 17}, {utc_midnight(2017, 1, 1), 18},
};

// GPS ns at which the new offset of `leap` takes effect (UTC 00:00:00 after the leap second).
constexpr int64_t gps_ns_of_leap_end(const LeapSecond& leap) {
  return (leap.utc_unix_s - Time::kGpsEpochUnixSeconds + leap.gps_minus_utc_s) * kNs;
}

// Splits before scaling so that large magnitudes keep sub-ns accuracy in the fraction.
int64_t seconds_to_ns(double seconds) {
  const double whole = std::floor(seconds);
  const double frac = seconds - whole;  // exact, in [0, 1)
  return static_cast<int64_t>(whole) * kNs + std::llround(frac * 1e9);
}

double ns_to_seconds(int64_t ns) {
  return static_cast<double>(floor_div(ns, kNs)) + static_cast<double>(floor_mod(ns, kNs)) * 1e-9;
}

// Formats a Unix-like ns count (86400 s days) as ISO 8601. If leap_second, the value is the
// repeated second 00:00:00.x and is printed as 23:59:60.x of the previous day.
std::string format_iso(int64_t unix_like_ns, bool leap_second, const char* suffix) {
  if (leap_second) unix_like_ns -= kNs;
  const int64_t sec = floor_div(unix_like_ns, kNs);
  const int64_t nanos = floor_mod(unix_like_ns, kNs);
  const int64_t days = floor_div(sec, Time::kSecondsPerDay);
  const int64_t sec_of_day = floor_mod(sec, Time::kSecondsPerDay);
  const CivilDate date = civil_from_days(days);
  const int hour = static_cast<int>(sec_of_day / 3600);
  const int minute = static_cast<int>(sec_of_day / 60 % 60);
  const int second = static_cast<int>(sec_of_day % 60) + (leap_second ? 1 : 0);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04lld-%02d-%02dT%02d:%02d:%02d.%09lld%s",
                static_cast<long long>(date.year), date.month, date.day, hour, minute, second,
                static_cast<long long>(nanos), suffix);
  return buf;
}

int64_t unix_like_ns_of_minute(int year, int month, int day, int hour, int minute) {
  const int64_t sec = days_from_civil(year, month, day) * Time::kSecondsPerDay +
                      static_cast<int64_t>(hour) * 3600 + static_cast<int64_t>(minute) * 60;
  return sec * kNs;
}

}  // namespace

Time Time::from_seconds(double seconds_since_gps_epoch) {
  return Time(seconds_to_ns(seconds_since_gps_epoch));
}

Time Time::from_week_tow(int week, double tow_s) {
  return Time(static_cast<int64_t>(week) * kNsPerWeek + seconds_to_ns(tow_s));
}

Time Time::from_utc_ns(int64_t unix_ns) {
  const int64_t leap = leap_seconds_at_utc(unix_ns);
  return Time(unix_ns + (leap - kGpsEpochUnixSeconds) * kNs);
}

Time Time::from_utc_calendar(int year, int month, int day, int hour, int minute, double second) {
  // Seconds are added in GPST from the start of the minute, so in a minute that ends with an
  // inserted leap second, 60.x lands exactly on 23:59:60.x.
  const Time minute_start = from_utc_ns(unix_like_ns_of_minute(year, month, day, hour, minute));
  return minute_start.add_seconds(second);
}

Time Time::from_gpst_calendar(int year, int month, int day, int hour, int minute, double second) {
  const int64_t unix_like_ns = unix_like_ns_of_minute(year, month, day, hour, minute);
  return Time(unix_like_ns - kGpsEpochUnixSeconds * kNs + seconds_to_ns(second));
}

Time Time::from_gpst_unix(int64_t unix_like_sec, double frac_sec) {
  return Time((unix_like_sec - kGpsEpochUnixSeconds) * kNs + seconds_to_ns(frac_sec));
}

int Time::leap_seconds_at_utc(int64_t unix_ns) {
  const int64_t unix_s = floor_div(unix_ns, kNs);
  // Newest first: most data is recent.
  for (int i = static_cast<int>(std::size(kLeapSeconds)) - 1; i >= 0; --i) {
    if (unix_s >= kLeapSeconds[i].utc_unix_s) return kLeapSeconds[i].gps_minus_utc_s;
  }
  return 0;
}

double Time::seconds() const { return ns_to_seconds(ns_); }

WeekTow Time::to_week_tow() const {
  const int64_t week = floor_div(ns_, kNsPerWeek);
  return {static_cast<int>(week), ns_to_seconds(ns_ - week * kNsPerWeek)};
}

int64_t Time::to_utc_ns() const { return ns_ + (kGpsEpochUnixSeconds - leap_seconds()) * kNs; }

int Time::leap_seconds() const {
  for (int i = static_cast<int>(std::size(kLeapSeconds)) - 1; i >= 0; --i) {
    if (ns_ >= gps_ns_of_leap_end(kLeapSeconds[i])) return kLeapSeconds[i].gps_minus_utc_s;
  }
  return 0;
}

bool Time::in_leap_second() const {
  for (const LeapSecond& leap : kLeapSeconds) {
    const int64_t end = gps_ns_of_leap_end(leap);
    if (ns_ >= end - kNs && ns_ < end) return true;
  }
  return false;
}

void Time::to_gpst_unix(int64_t& sec, double& frac) const {
  const int64_t unix_like_ns = ns_ + kGpsEpochUnixSeconds * kNs;
  sec = floor_div(unix_like_ns, kNs);
  frac = static_cast<double>(floor_mod(unix_like_ns, kNs)) / 1e9;  // <= 0.999999999
}

std::string Time::to_iso_utc() const { return format_iso(to_utc_ns(), in_leap_second(), "Z"); }

std::string Time::to_iso_gpst() const {
  return format_iso(ns_ + kGpsEpochUnixSeconds * kNs, false, "");
}

Time Time::add_seconds(double delta_s) const { return Time(ns_ + seconds_to_ns(delta_s)); }

double diff_seconds(Time a, Time b) { return ns_to_seconds(diff_ns(a, b)); }

std::optional<Time> Time::parse_iso(const std::string& text, bool gpst) {
  int y, mo, d, h, mi, consumed = 0;
  double s;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2d%*1[T ]%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &s,
                  &consumed) != 6)
    return std::nullopt;
  std::string rest = text.substr(static_cast<size_t>(consumed));
  if (rest == "Z" && !gpst) rest.clear();
  if (!rest.empty() || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || s < 0 ||
      s >= 61)
    return std::nullopt;
  return gpst ? from_gpst_calendar(y, mo, d, h, mi, s) : from_utc_calendar(y, mo, d, h, mi, s);
}

}  // namespace livgo
