// `livgo time`: one instant in every time form livgo meets (ISO UTC, ISO GPST, GPS week + TOW,
// GPS seconds, Unix seconds), with the leap seconds in force. Handy when matching bag stamps
// (UTC) to RINEX epochs (GPST).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/time.hpp"

namespace livgo::cli {

namespace {

struct TimeArgs {
  std::string when;
  std::string scale = "utc";
  std::optional<int> week;
  std::optional<double> tow;
  std::optional<double> gps_seconds;
  std::optional<double> unix_seconds;
};

void print(Time t) {
  const WeekTow wt = t.to_week_tow();
  char line[256];
  std::cout << "UTC          " << t.to_iso_utc() << "\n";
  std::cout << "GPST         " << t.to_iso_gpst() << "\n";
  std::snprintf(line, sizeof(line), "GPS week     %d\nTOW          %.9f s\n", wt.week, wt.tow);
  std::cout << line;
  std::snprintf(line, sizeof(line), "GPS seconds  %.9f\nUnix (UTC)   %.9f\n", t.seconds(),
                static_cast<double>(t.to_utc_ns()) * 1e-9);
  std::cout << line;
  std::cout << "GPS-UTC      " << t.leap_seconds() << " s\n";
}

}  // namespace

void register_time_command(CLI::App& app) {
  auto args = std::make_shared<TimeArgs>();
  auto* cmd = app.add_subcommand("time", "Convert between UTC, GPS time and GPS week/TOW");
  cmd->add_option("when", args->when, "ISO date-time, e.g. 2017-01-01T00:00:00Z");
  cmd->add_option("--scale", args->scale, "time scale of WHEN: utc or gpst")
      ->check(CLI::IsMember({"utc", "gpst"}))
      ->capture_default_str();
  auto* week = cmd->add_option("--week", args->week, "GPS week (with --tow)");
  auto* tow = cmd->add_option("--tow", args->tow, "GPS time of week, s (with --week)");
  week->needs(tow);
  tow->needs(week);
  auto* gps = cmd->add_option("--gps-seconds", args->gps_seconds, "seconds since 1980-01-06 GPST");
  auto* unix_s = cmd->add_option("--unix", args->unix_seconds, "Unix time (UTC), s");
  auto* when = cmd->get_option("when");
  when->excludes(week)->excludes(gps)->excludes(unix_s);
  gps->excludes(week)->excludes(unix_s);
  unix_s->excludes(week);
  cmd->callback([args] {
    Time t;
    if (args->week) {
      t = Time::from_week_tow(*args->week, *args->tow);
    } else if (args->gps_seconds) {
      t = Time::from_seconds(*args->gps_seconds);
    } else if (args->unix_seconds) {
      t = Time::from_utc_ns(static_cast<int64_t>(std::llround(*args->unix_seconds * 1e9)));
    } else if (!args->when.empty()) {
      const auto parsed = Time::parse_iso(args->when, args->scale == "gpst");
      if (!parsed) {
        throw CLI::ValidationError("when", "'" + args->when +
                                               "' is not an ISO date-time like "
                                               "2017-01-01T00:00:00Z");
      }
      t = *parsed;
    } else {
      throw CLI::ValidationError("time", "give a date-time, --week/--tow, --gps-seconds or --unix");
    }
    print(t);
  });
}

}  // namespace livgo::cli
