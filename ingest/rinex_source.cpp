#include "ingest/rinex_source.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/rtklib/navigation.hpp"
#include "ingest/rinex_line_check.hpp"

namespace livgo::ingest {

namespace {

std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

// Ephemerides received at their transmission time unless it is missing or implausible.
Time received_at(Time ttr, Time toe) {
  const std::int64_t day = 86400 * Time::kNsPerSecond;
  if (ttr.ns() == 0 || std::abs(diff_ns(ttr, toe)) > day) {
    return toe.add_ns(-2 * 3600 * Time::kNsPerSecond);
  }
  return ttr;
}

}  // namespace

RinexObsSource::RinexObsSource(const std::string& path, const rtk::Navigation* nav)
    : topic_(file_name(path)) {
  summary_.path = path;
  summary_.format = "rinex_obs";
  if (detect_format(path) != "rinex_obs") {
    throw InputError(path + ":1",
                     "not a RINEX observation file (first line lacks "
                     "'RINEX VERSION / TYPE' with type O)");
  }
  rtk::ObservationFile file = rtk::read_rinex_obs(path, nav);
  station_ = file.station;
  epochs_ = std::move(file.epochs);
  std::stable_sort(epochs_.begin(), epochs_.end(),
                   [](const GnssEpoch& a, const GnssEpoch& b) { return a.t < b.t; });
  TopicSummary& ts = summary_.topic(topic_);
  ts.type = "rinex_obs";
  const std::size_t before = epochs_.size();
  epochs_.erase(std::unique(epochs_.begin(), epochs_.end(),
                            [](const GnssEpoch& a, const GnssEpoch& b) { return a.t == b.t; }),
                epochs_.end());
  ts.read = before;
  if (before != epochs_.size()) ts.dropped["duplicate"] = before - epochs_.size();
  // RTKLIB reads what it can of a damaged line (sscanf on the field: "2123?567.123" is 2123 m)
  // or skips it silently: the observations such lines carry are dropped, not delivered wrong.
  const DamagedLines damaged = drop_damaged_observations(path, epochs_);
  for (const auto& [what, n] : damaged.lines) ts.removed[what] += n;
  if (!damaged.message.empty()) {
    summary_.errors.push_back(damaged.message);
    spdlog::warn("{}", damaged.message);
  }
}

std::optional<SensorMessage> RinexObsSource::next() {
  if (next_ >= epochs_.size()) return std::nullopt;
  GnssEpoch& epoch = epochs_[next_++];
  ++summary_.topic(topic_).delivered;
  const Time t = epoch.t;
  SensorMessage m{t, topic_, 0, std::move(epoch)};
  return m;
}

RinexNavSource::RinexNavSource(const std::vector<std::string>& paths) {
  if (paths.empty()) throw Error("RINEX navigation: no file given");
  summary_.path = paths.front();
  for (std::size_t i = 1; i < paths.size(); ++i) summary_.path += "," + paths[i];
  summary_.format = "rinex_nav";
  for (const auto& p : paths) {
    const std::string format = detect_format(p);
    if (format != "rinex_nav") {
      throw InputError(p + ":1",
                       "not a RINEX navigation file (first line lacks "
                       "'RINEX VERSION / TYPE' with type N/G/L/...)");
    }
  }
  navigation_ = rtk::read_rinex_nav(paths);
  const std::string topic = file_name(paths.front());
  TopicSummary& ts = summary_.topic(topic);
  ts.type = "rinex_nav";
  for (auto& eph : rtk::kepler_ephemerides(navigation_)) {
    const Time t = received_at(eph.ttr, eph.toe);
    messages_.push_back({t, topic, 0, std::move(eph)});
  }
  for (auto& eph : rtk::glonass_ephemerides(navigation_)) {
    const Time t = received_at(eph.tof, eph.toe);
    messages_.push_back({t, topic, 0, std::move(eph)});
  }
  if (messages_.empty()) throw InputError(paths.front(), "no ephemeris in the navigation file(s)");
  std::stable_sort(messages_.begin(), messages_.end(),
                   [](const SensorMessage& a, const SensorMessage& b) { return a.t < b.t; });
  const Time earliest = messages_.front().t;
  const rtk::KlobucharParameters k = rtk::klobuchar_parameters(navigation_);
  const bool has_iono =
      std::any_of(std::begin(k.alpha), std::end(k.alpha), [](double v) { return v != 0.0; });
  if (has_iono) {
    messages_.insert(messages_.begin(),
                     SensorMessage{earliest, topic, 0, IonoParameters{earliest, k}});
  }
  ts.read = messages_.size();
}

std::optional<SensorMessage> RinexNavSource::next() {
  if (next_ >= messages_.size()) return std::nullopt;
  ++summary_.topics.begin()->second.delivered;
  return std::move(messages_[next_++]);
}

std::string detect_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::string head(4096, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind("#ROSBAG V2.0", 0) == 0) return "rosbag1";
  const std::size_t eol = head.find('\n');
  const std::string first = head.substr(0, eol);
  if (first.find("RINEX VERSION / TYPE") != std::string::npos && first.size() > 20) {
    const char type = first[20];
    if (type == 'O') return "rinex_obs";
    if (type == 'N' || type == 'G' || type == 'L' || type == 'H' || type == 'C' || type == 'J' ||
        type == 'E' || type == 'I') {
      return "rinex_nav";
    }
    return "";
  }
  // UBX: sync chars 0xB5 0x62 somewhere near the start (logs may begin mid-message or with
  // NMEA text).
  for (std::size_t i = 0; i + 1 < head.size(); ++i) {
    if (static_cast<unsigned char>(head[i]) == 0xB5 &&
        static_cast<unsigned char>(head[i + 1]) == 0x62) {
      return "ubx";
    }
  }
  return "";
}

}  // namespace livgo::ingest
