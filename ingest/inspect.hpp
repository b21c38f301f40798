#pragma once
// What a set of input files holds (`livgo inspect`): per bag topic count, rate, span and
// largest gap; per GNSS source epochs, satellites and signals per system, loss-of-lock and
// slip counts, ephemerides per system. Gathering only; printing is the command's job.
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "ingest/rosbag_source.hpp"
#include "ingest/source_summary.hpp"

namespace livgo::ingest {

struct TopicStats {
  std::string topic;
  std::string type;
  std::size_t count = 0;
  double start_gpst_s = 0.0;
  double end_gpst_s = 0.0;
  double rate_hz = 0.0;    // (count - 1) / span; 0 for fewer than two messages
  double max_gap_s = 0.0;  // largest interval between consecutive messages
  // With InspectOptions::decode, for the topics `livgo map` reads: what decoding kept and
  // dropped (the bag source's own counts).
  std::optional<TopicSummary> decoded;
};

struct GnssStats {
  std::size_t epochs = 0;
  std::size_t observations = 0;              // signals x epochs
  std::map<char, std::set<int>> satellites;  // system letter -> PRNs
  std::set<std::string> signals;             // "G1C", "E5Q", ...
  std::size_t lli = 0;                       // observations with any LLI bit
  std::size_t slips = 0;                     // observations with the slip bit
  std::map<char, std::size_t> ephemerides;   // system letter -> records
  // Observations of satellites no ephemeris in the inspected files covers; only meaningful
  // when `checked_ephemerides` (some navigation data was inspected along).
  std::size_t observations_without_ephemeris = 0;
  std::set<std::string> satellites_without_ephemeris;
  bool checked_ephemerides = false;

  bool empty() const { return epochs == 0 && ephemerides.empty(); }
};

struct SourceReport {
  std::string path;
  std::string format;  // "rosbag1", "rinex_obs", "rinex_nav", "ubx"
  std::optional<double> start_gpst_s, end_gpst_s;
  std::vector<TopicStats> topics;  // bags: every topic in the bag
  GnssStats gnss;
  std::vector<std::string> errors;  // problems met (counted, not fatal)
};

struct InspectOptions {
  RigTime time;  // bag stamps -> GPS time
  // Set: bags are also read as `livgo map` reads them (these topics, every payload decoded,
  // corrupt and unusable messages counted), which costs a full read of the bag. Unset: sensor
  // messages are only counted from the bag's index; GNSS messages are decoded either way.
  std::optional<RosbagSourceOptions> decode;
};

// Throws InputError naming the file for a file of unknown format or one that cannot be read at
// all; anything less is recorded in the report's errors.
SourceReport inspect_file(const std::string& path, const InspectOptions& options);
// Every file, then observations checked against the ephemerides of all of them.
std::vector<SourceReport> inspect_files(const std::vector<std::string>& paths,
                                        const InspectOptions& options);

}  // namespace livgo::ingest
