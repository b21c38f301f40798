#include "ingest/inspect.hpp"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>

#include "core/error.hpp"
#include "core/rtklib/navigation.hpp"
#include "ingest/checked_message_reader.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/ros_conversions.hpp"
#include "ingest/ubx_source.hpp"

namespace livgo::ingest {

namespace {

struct TopicAccumulator {
  TopicStats stats;
  Time first, last;
  double max_gap_s = 0.0;

  void add(Time t) {
    if (stats.count == 0) first = last = t;
    if (stats.count > 0) {
      max_gap_s = std::max(max_gap_s, diff_seconds(t, last));
      first = std::min(first, t);
    }
    last = std::max(last, t);
    ++stats.count;
  }
  TopicStats finish() {
    stats.start_gpst_s = first.seconds();
    stats.end_gpst_s = last.seconds();
    const double span = diff_seconds(last, first);
    // Messages that all arrive within 10 ms (ephemerides sent as one burst) have no rate: the
    // quotient would be a meaningless 1e9 Hz.
    stats.rate_hz = stats.count > 1 && span >= 0.01 ? (stats.count - 1) / span : 0.0;
    stats.max_gap_s = max_gap_s;
    return stats;
  }
};

void add_epoch(GnssStats& g, const GnssEpoch& epoch) {
  ++g.epochs;
  for (const auto& o : epoch.observations) {
    const char letter = system_letter(o.sat.system);
    g.satellites[letter].insert(o.sat.prn);
    g.signals.insert(std::string(1, letter) + o.code_string());
    ++g.observations;
    if (o.lli) ++g.lli;
    if (o.lli & kLliSlip) ++g.slips;
  }
}

void extend_span(SourceReport& r, Time t) {
  const double s = t.seconds();
  if (!r.start_gpst_s || s < *r.start_gpst_s) r.start_gpst_s = s;
  if (!r.end_gpst_s || s > *r.end_gpst_s) r.end_gpst_s = s;
}

// Ephemeris records of a message, for the per-system counts and the coverage check.
void count_ephemeris(SourceReport& r, const SensorData& data, std::set<std::string>& covered) {
  if (const auto* e = std::get_if<rtk::KeplerEphemeris>(&data)) {
    ++r.gnss.ephemerides[system_letter(e->sat.system)];
    covered.insert(e->sat.to_string());
  } else if (const auto* g = std::get_if<rtk::GlonassEphemeris>(&data)) {
    ++r.gnss.ephemerides['R'];
    covered.insert(g->sat.to_string());
  }
}

// The bag read as the pipeline reads it: the source's per-topic counts and warnings.
void decode_bag(const std::string& path, const RosbagSourceOptions& options, SourceReport& r) {
  RosbagSource source(path, options);
  while (source.next()) {
  }
  const SourceSummary& summary = source.summary();
  for (TopicStats& t : r.topics) {
    const auto found = summary.topics.find(t.topic);
    if (found != summary.topics.end()) t.decoded = found->second;
  }
  for (const std::string& e : summary.errors) {
    if (std::find(r.errors.begin(), r.errors.end(), e) == r.errors.end()) r.errors.push_back(e);
  }
}

SourceReport inspect_bag(const std::string& path, const InspectOptions& options,
                         std::set<std::string>& covered) {
  SourceReport r;
  r.path = path;
  r.format = "rosbag1";
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw InputError(path,
                     "ROS bag has no index (the recording was cut short?); "
                     "`rosbag reindex` can recover it");
  } catch (const std::exception& e) {
    throw InputError(path, std::string("not a readable ROS1 bag: ") + e.what());
  }
  std::map<std::string, TopicAccumulator> topics;
  CheckedMessageReader reader(path);
  try {
    rosbag::View view(bag);
    for (const rosbag::MessageInstance& m : view) {
      const Time t = gps_from_bag_stamp(m.getTime(), options.time.bag_to_gps_s);
      TopicAccumulator& acc = topics[m.getTopic()];
      acc.stats.topic = m.getTopic();
      acc.stats.type = m.getDataType();
      acc.add(t);
      extend_span(r, t);
      // GNSS content is decoded (small messages); sensor data is only counted from the index.
      ConversionNotes notes;
      const std::string& type = m.getDataType();
      if (type == "gnss_comm/GnssMeasMsg") {
        if (auto msg = reader.read<gnss_comm::GnssMeasMsg>(m)) {
          if (auto epoch = epoch_from_gnss_comm(*msg, notes)) add_epoch(r.gnss, *epoch);
        }
      } else if (type == "gnss_comm/GnssEphemMsg") {
        if (auto msg = reader.read<gnss_comm::GnssEphemMsg>(m)) {
          if (auto eph = ephemeris_from_gnss_comm(*msg, notes))
            count_ephemeris(r, SensorData(*eph), covered);
        }
      } else if (type == "gnss_comm/GnssGloEphemMsg") {
        if (auto msg = reader.read<gnss_comm::GnssGloEphemMsg>(m)) {
          if (auto eph = glonass_ephemeris_from_gnss_comm(*msg, notes))
            count_ephemeris(r, SensorData(*eph), covered);
        }
      }
    }
  } catch (const std::exception& e) {
    r.errors.push_back(path +
                       ": corrupt ROS bag data, statistics cover the part before it: " + e.what());
  }
  for (auto& entry : topics) r.topics.push_back(entry.second.finish());
  if (options.decode) decode_bag(path, *options.decode, r);
  return r;
}

SourceReport inspect_rinex_obs(const std::string& path) {
  RinexObsSource source(path);
  SourceReport r;
  r.path = path;
  r.format = "rinex_obs";
  while (auto m = source.next()) {
    add_epoch(r.gnss, std::get<GnssEpoch>(m->data));
    extend_span(r, m->t);
  }
  r.errors = source.summary().errors;
  return r;
}

SourceReport inspect_rinex_nav(const std::string& path, std::set<std::string>& covered) {
  RinexNavSource source({path});
  SourceReport r;
  r.path = path;
  r.format = "rinex_nav";
  while (auto m = source.next()) {
    count_ephemeris(r, m->data, covered);
    extend_span(r, m->t);
  }
  return r;
}

SourceReport inspect_ubx(const std::string& path, std::set<std::string>& covered) {
  UbxSource source(path);
  SourceReport r;
  r.path = path;
  r.format = "ubx";
  while (auto m = source.next()) {
    if (const auto* epoch = std::get_if<GnssEpoch>(&m->data)) add_epoch(r.gnss, *epoch);
    count_ephemeris(r, m->data, covered);
    extend_span(r, m->t);
  }
  r.errors = source.summary().errors;
  return r;
}

SourceReport inspect_one(const std::string& path, const InspectOptions& options,
                         std::set<std::string>& covered) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such file");
  const std::string format = detect_format(path);
  if (format == "rosbag1") return inspect_bag(path, options, covered);
  if (format == "rinex_obs") return inspect_rinex_obs(path);
  if (format == "rinex_nav") return inspect_rinex_nav(path, covered);
  if (format == "ubx") return inspect_ubx(path, covered);
  throw InputError(path,
                   "unknown format (not a ROS1 bag, RINEX observation/navigation file or "
                   "u-blox UBX log)");
}

}  // namespace

SourceReport inspect_file(const std::string& path, const InspectOptions& options) {
  std::set<std::string> covered;
  return inspect_one(path, options, covered);
}

std::vector<SourceReport> inspect_files(const std::vector<std::string>& paths,
                                        const InspectOptions& options) {
  std::vector<SourceReport> reports;
  std::set<std::string> covered;
  bool any_ephemeris = false;
  for (const auto& path : paths) {
    reports.push_back(inspect_one(path, options, covered));
    any_ephemeris = any_ephemeris || !reports.back().gnss.ephemerides.empty();
  }
  if (!any_ephemeris) return reports;
  // Second pass over the observation sources: which satellites no ephemeris covers.
  for (auto& r : reports) {
    if (r.gnss.epochs == 0) continue;
    r.gnss.checked_ephemerides = true;
    for (const auto& [letter, prns] : r.gnss.satellites) {
      for (int prn : prns) {
        const auto sys = system_from_letter(letter);
        if (!sys) continue;
        const std::string id = SatelliteId{*sys, static_cast<std::uint8_t>(prn)}.to_string();
        if (!covered.count(id)) r.gnss.satellites_without_ephemeris.insert(id);
      }
    }
  }
  // Observation counts of the uncovered satellites need the epochs again: re-read only the
  // sources that have some (rare in good data).
  for (auto& r : reports) {
    if (r.gnss.satellites_without_ephemeris.empty()) continue;
    const auto count_in = [&](const GnssEpoch& e) {
      for (const auto& o : e.observations)
        r.gnss.observations_without_ephemeris +=
            r.gnss.satellites_without_ephemeris.count(o.sat.to_string());
    };
    try {
      if (r.format == "rinex_obs") {
        RinexObsSource source(r.path);
        while (auto m = source.next()) count_in(std::get<GnssEpoch>(m->data));
      } else if (r.format == "ubx") {
        UbxSource source(r.path);
        while (auto m = source.next())
          if (const auto* e = std::get_if<GnssEpoch>(&m->data)) count_in(*e);
      } else if (r.format == "rosbag1") {
        rosbag::Bag bag(r.path, rosbag::bagmode::Read);
        rosbag::View view(bag);
        CheckedMessageReader reader(r.path);
        for (const rosbag::MessageInstance& m : view) {
          if (m.getDataType() != "gnss_comm/GnssMeasMsg") continue;
          ConversionNotes notes;
          if (auto msg = reader.read<gnss_comm::GnssMeasMsg>(m))
            if (auto e = epoch_from_gnss_comm(*msg, notes)) count_in(*e);
        }
      }
    } catch (const std::exception&) {
      // The first pass met and recorded the same problem.
    }
    r.errors.push_back(r.path + ": " + std::to_string(r.gnss.observations_without_ephemeris) +
                       " observations of " +
                       std::to_string(r.gnss.satellites_without_ephemeris.size()) +
                       " satellites without an ephemeris in the inspected files");
  }
  return reports;
}

}  // namespace livgo::ingest
