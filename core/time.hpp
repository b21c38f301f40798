// GPS time (GPST) with conversions to GPS week/time-of-week, UTC and calendar strings.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace livgo {

// Full GPS week count since the GPS epoch (not modulo 1024) and seconds into that week.
struct WeekTow {
  int week;
  double tow;  // [0, 604800)
};

// An instant in the GPS time scale, stored as int64 nanoseconds since the GPS epoch
// (1980-01-06T00:00:00Z). GPST is continuous (no leap seconds), so differences are exact.
// The int64 range covers about +-292 years around 1980.
//
// UTC is represented as int64 nanoseconds since the Unix epoch (1970-01-01T00:00:00Z) in the
// POSIX convention: every UTC day has exactly 86400 s, so an inserted leap second 23:59:60 has no
// value of its own. Choice made here: GPS instants inside an inserted second map onto the
// following (repeated) second, i.e. 23:59:60.x -> the Unix value of 00:00:00.x. Consequently
// UTC->GPST->UTC is exact for every Unix value (a Unix value in [00:00:00, 00:00:01) after a
// leap means the real 00:00:00.x, never 23:59:60.x), and GPST->UTC->GPST is exact everywhere
// except inside an inserted second, where it comes back 1 s later. Calendar input/output
// (from_utc_calendar / to_iso_utc) does represent 23:59:60 exactly.
//
// The leap-second table ends at 2017-01-01 (GPS-UTC = 18 s); it must be extended if IERS
// announces another one.
class Time {
 public:
  static constexpr int64_t kNsPerSecond = 1000000000;
  static constexpr int64_t kSecondsPerDay = 86400;
  static constexpr int64_t kSecondsPerWeek = 7 * kSecondsPerDay;
  static constexpr int64_t kNsPerWeek = kSecondsPerWeek * kNsPerSecond;
  // 1980-01-06T00:00:00Z in seconds since the Unix epoch; GPS-UTC was 0 s at that instant.
  static constexpr int64_t kGpsEpochUnixSeconds = 315964800;

  // The GPS epoch.
  constexpr Time() = default;

  static constexpr Time from_ns(int64_t ns_since_gps_epoch) { return Time(ns_since_gps_epoch); }
  // Rounded to the nearest ns. A double holds only ~0.2 us at today's magnitudes (~1.4e9 s), so
  // prefer from_ns / from_week_tow / from_gpst_unix when ns precision matters.
  static Time from_seconds(double seconds_since_gps_epoch);
  // tow_s may lie outside [0, 604800); it is simply added to the start of the week.
  static Time from_week_tow(int week, double tow_s);
  static Time from_utc_ns(int64_t unix_ns);
  // Broken-down UTC. second may be in [60, 61) during an inserted leap second (23:59:60.x).
  // Month outside 1..12 and day outside the month are normalized arithmetically.
  static Time from_utc_calendar(int year, int month, int day, int hour, int minute, double second);
  // Broken-down GPST (the GPS scale labelled with the proleptic Gregorian calendar).
  static Time from_gpst_calendar(int year, int month, int day, int hour, int minute, double second);
  // GPST as seconds since 1970-01-01 counted in the GPS scale (GPS epoch = 315964800), the
  // RTKLIB gtime_t {time, sec} convention. frac_sec may be any value, including negative.
  static Time from_gpst_unix(int64_t unix_like_sec, double frac_sec);

  // "YYYY-MM-DDTHH:MM:SS[.fff][Z]" (a space may replace the T) in UTC, or in GPST when
  // `gpst` (then without Z). nullopt when malformed.
  static std::optional<Time> parse_iso(const std::string& text, bool gpst = false);

  // GPS-UTC in seconds in effect at the given UTC instant (0 before 1981-07-01).
  static int leap_seconds_at_utc(int64_t unix_ns);

  constexpr int64_t ns() const { return ns_; }
  double seconds() const;
  // Floor division, so negative times give negative weeks and tow still in [0, 604800).
  WeekTow to_week_tow() const;
  int64_t to_utc_ns() const;
  // GPS-UTC in seconds at this GPS instant, consistent with to_utc_ns(): during an inserted
  // leap second it still returns the old count (the new count applies from the next 00:00:00).
  int leap_seconds() const;
  // True if this instant lies inside an inserted leap second (UTC 23:59:60.x).
  bool in_leap_second() const;
  // frac is in [0, 1) for every instant, negative ones included.
  void to_gpst_unix(int64_t& sec, double& frac) const;
  // "2017-01-01T00:00:00.000000000Z"; prints 23:59:60.x during an inserted leap second.
  std::string to_iso_utc() const;
  // "2017-01-01T00:00:18.000000000" with no 'Z', since GPST is not UTC.
  std::string to_iso_gpst() const;

  constexpr Time add_ns(int64_t delta_ns) const { return Time(ns_ + delta_ns); }
  // delta rounded to the nearest ns.
  Time add_seconds(double delta_s) const;

  friend constexpr bool operator==(Time a, Time b) { return a.ns_ == b.ns_; }
  friend constexpr bool operator!=(Time a, Time b) { return a.ns_ != b.ns_; }
  friend constexpr bool operator<(Time a, Time b) { return a.ns_ < b.ns_; }
  friend constexpr bool operator<=(Time a, Time b) { return a.ns_ <= b.ns_; }
  friend constexpr bool operator>(Time a, Time b) { return a.ns_ > b.ns_; }
  friend constexpr bool operator>=(Time a, Time b) { return a.ns_ >= b.ns_; }

 private:
  constexpr explicit Time(int64_t ns) : ns_(ns) {}

  int64_t ns_ = 0;
};

// a - b in nanoseconds (exact).
constexpr int64_t diff_ns(Time a, Time b) { return a.ns() - b.ns(); }
// a - b in seconds.
double diff_seconds(Time a, Time b);

}  // namespace livgo
