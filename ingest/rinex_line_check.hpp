#pragma once
// Line-level check of a RINEX 2.x / 3.x observation file body, beside RTKLIB's reader.
//
// RTKLIB skips a malformed epoch line silently and reads a damaged observation field with
// sscanf, so "2123?567.123" becomes a pseudorange of 2123 m: a silently wrong value. This walks
// the body with the layout the header declares (observation types per system, 16-character
// fields: F14.3 + LLI + signal strength) and reports every line that does not fit, with the
// epoch and satellite it belongs to, so the reader can drop exactly those observations.
#include <cstddef>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/gnss.hpp"
#include "core/time.hpp"

namespace livgo::ingest {

struct RinexLineProblem {
  std::size_t line = 0;  // 1-based line number in the file
  std::string what;      // "malformed epoch line", "malformed observation field", ...
  // The epoch and satellite whose observations the line carries, when known (an observation
  // line); epoch only for a damaged satellite list.
  std::optional<Time> epoch;
  std::optional<SatelliteId> sat;
};

// Problems in reading order; empty for a clean file. Never throws on content.
std::vector<RinexLineProblem> check_rinex_obs_lines(std::istream& in);

struct DamagedLines {
  std::map<std::string, std::size_t> lines;  // by kind of problem
  std::size_t observations_dropped = 0;
  // "FILE:LINE: what (N damaged lines in the file; M observations on them dropped)"; empty
  // for a clean file.
  std::string message;
};

// Checks the file at `path` and removes from `epochs` (sorted by time, as RTKLIB read them
// from that file) every observation a damaged line carried.
DamagedLines drop_damaged_observations(const std::string& path, std::vector<GnssEpoch>& epochs);

}  // namespace livgo::ingest
