#include "ingest/rinex_line_check.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <map>

namespace livgo::ingest {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \r");
  return s.substr(b, e - b + 1);
}

std::string columns(const std::string& line, std::size_t from, std::size_t count) {
  if (from >= line.size()) return "";
  return line.substr(from, count);
}

bool parse_int(const std::string& text, int& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  const long v = std::strtol(t.c_str(), &end, 10);
  if (*end != '\0') return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_double(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return *end == '\0' && std::isfinite(out);
}

// One 16-character observation field: F14.3 value (blank: not observed), LLI, signal strength.
bool field_ok(const std::string& field) {
  const std::string value = trim(columns(field, 0, 14));
  if (!value.empty()) {
    double v = 0.0;
    if (!parse_double(value, v)) return false;
    if (value.find_first_of("eEdD") != std::string::npos) return false;  // F14.3 has no exponent
  }
  for (std::size_t i = 14; i < 16 && i < field.size(); ++i) {
    const char c = field[i];
    if (c != ' ' && c != '\r' && (c < '0' || c > '9')) return false;
  }
  return true;
}

// Fields of an observation line from column `from`, `count` at most.
bool fields_ok(const std::string& line, std::size_t from, std::size_t count) {
  std::string body = line;
  while (!body.empty() && (body.back() == ' ' || body.back() == '\r')) body.pop_back();
  if (body.size() > from + 16 * count) return false;  // more fields than the header declares
  for (std::size_t k = 0; k < count && from + 16 * k < body.size(); ++k) {
    if (!field_ok(columns(body, from + 16 * k, 16))) return false;
  }
  return true;
}

std::optional<SatelliteId> satellite_of(const std::string& text, bool blank_is_gps) {
  if (text.size() < 3) return std::nullopt;
  std::string t = text.substr(0, 3);
  if (t[0] == ' ' && blank_is_gps) t[0] = 'G';
  if (t[1] == ' ') t[1] = '0';  // "G 5" as some writers put it
  return SatelliteId::parse(t);
}

bool valid_calendar(int mo, int d, int h, int mi, double s) {
  return mo >= 1 && mo <= 12 && d >= 1 && d <= 31 && h >= 0 && h <= 23 && mi >= 0 && mi <= 59 &&
         s >= 0.0 && s < 61.0;
}

struct Header {
  bool rinex3 = false;
  std::map<char, std::size_t> types_per_system;  // RINEX 3
  std::size_t types = 0;                          // RINEX 2
  std::size_t lines = 0;
};

Header read_header(std::istream& in) {
  Header h;
  std::string line;
  char system = 0;
  while (std::getline(in, line)) {
    ++h.lines;
    const std::string label = columns(line, 60, 20);
    if (h.lines == 1) h.rinex3 = columns(line, 5, 1) == "3" || columns(line, 5, 1) == "4";
    if (label.rfind("SYS / # / OBS TYPES", 0) == 0) {
      int n = 0;
      if (line[0] != ' ' && parse_int(columns(line, 3, 3), n)) {
        system = line[0];
        h.types_per_system[system] = static_cast<std::size_t>(std::max(n, 0));
      }
    } else if (label.rfind("# / TYPES OF OBSERV", 0) == 0) {
      int n = 0;
      if (parse_int(columns(line, 0, 6), n)) h.types = static_cast<std::size_t>(std::max(n, 0));
    } else if (label.rfind("END OF HEADER", 0) == 0) {
      break;
    }
  }
  return h;
}

class Checker {
 public:
  Checker(std::istream& in, Header header) : in_(in), header_(std::move(header)) {
    number_ = header_.lines;
  }

  std::vector<RinexLineProblem> run() {
    if (header_.rinex3) {
      rinex3();
    } else {
      rinex2();
    }
    return std::move(problems_);
  }

 private:
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    return true;
  }
  void report(const std::string& what, std::optional<Time> epoch = std::nullopt,
              std::optional<SatelliteId> sat = std::nullopt) {
    problems_.push_back({number_, what, epoch, sat});
  }
  void skip_special_records(int n) {
    std::string line;
    for (int i = 0; i < n && next(line); ++i) {
    }
  }

  // "> yyyy mm dd hh mm ss.sssssss  f nnn", then nnn satellite lines.
  void rinex3() {
    std::string line;
    bool have = next(line);
    while (have) {
      if (line.empty() || line[0] != '>') {
        // Outside an epoch: a satellite line of a skipped (malformed) epoch, or stray text.
        if (!trim(line).empty() && !after_bad_epoch_) report("line outside any epoch");
        have = next(line);
        continue;
      }
      int y, mo, d, h, mi, flag, n;
      double s;
      char extra = 0;
      // Event records (flags 2-5) may leave the date blank; n header lines follow.
      if (parse_int(columns(line, 31, 1), flag) && flag >= 2 && flag <= 5 &&
          parse_int(columns(line, 32, 3), n) && n >= 0) {
        after_bad_epoch_ = false;
        skip_special_records(n);
        have = next(line);
        continue;
      }
      const int got = std::sscanf(line.c_str() + 1, "%d %d %d %d %d %lf %d %d %c", &y, &mo, &d,
                                  &h, &mi, &s, &flag, &n, &extra);
      if (got < 8 || !valid_calendar(mo, d, h, mi, s) || n < 0 || n > 999 || flag < 0 ||
          flag > 6) {
        report("malformed epoch line");
        after_bad_epoch_ = true;
        have = next(line);
        continue;
      }
      after_bad_epoch_ = false;
      if (flag >= 2 && flag <= 5) {  // events: n header records follow
        skip_special_records(n);
        have = next(line);
        continue;
      }
      const Time epoch = Time::from_gpst_calendar(y, mo, d, h, mi, s);
      int seen = 0;
      have = next(line);
      while (have && seen < n && !(line.size() > 0 && line[0] == '>')) {
        ++seen;
        const auto sat = satellite_of(line, false);
        const auto types = sat ? header_.types_per_system.find(line[0])
                               : header_.types_per_system.end();
        if (!sat || types == header_.types_per_system.end()) {
          report("observation line of an unknown satellite or system", epoch);
        } else if (!fields_ok(line, 3, types->second)) {
          report("malformed observation field", epoch, sat);
        }
        have = next(line);
      }
      if (seen < n) report("epoch announces " + std::to_string(n) + " satellites, " +
                           std::to_string(seen) + " lines follow", epoch);
    }
  }

  // " yy mm dd hh mm ss.sssssss  f nn" + satellite list (12 per line), then per satellite
  // ceil(types / 5) lines of five fields.
  void rinex2() {
    std::string line;
    const std::size_t lines_per_sat = std::max<std::size_t>(1, (header_.types + 4) / 5);
    while (next(line)) {
      if (trim(line).empty()) continue;
      int yy, mo, d, h, mi, flag, n;
      double s;
      // Event records (flags 2-5) may leave the date blank; n header lines follow.
      if (parse_int(columns(line, 26, 3), flag) && flag >= 2 && flag <= 5 &&
          parse_int(columns(line, 29, 3), n) && n >= 0) {
        after_bad_epoch_ = false;
        skip_special_records(n);
        continue;
      }
      const bool parsed = parse_int(columns(line, 0, 3), yy) && parse_int(columns(line, 3, 3), mo) &&
                          parse_int(columns(line, 6, 3), d) && parse_int(columns(line, 9, 3), h) &&
                          parse_int(columns(line, 12, 3), mi) &&
                          parse_double(columns(line, 15, 11), s) &&
                          parse_int(columns(line, 26, 3), flag) &&
                          parse_int(columns(line, 29, 3), n);
      if (!parsed || !valid_calendar(mo, d, h, mi, s) || n < 0 || flag < 0 || flag > 6 ||
          yy < 0 || yy > 99) {
        // Data lines of an epoch whose header line is gone look like this too: one report
        // per run of unreadable lines.
        if (!after_bad_epoch_) report("malformed epoch line");
        after_bad_epoch_ = true;
        continue;
      }
      after_bad_epoch_ = false;
      if (flag >= 2 && flag <= 5) {
        skip_special_records(n);
        continue;
      }
      const Time epoch = Time::from_gpst_calendar(yy < 80 ? 2000 + yy : 1900 + yy, mo, d, h, mi, s);
      std::vector<std::optional<SatelliteId>> sats;
      std::string list = line;
      for (int i = 0; i < n; ++i) {
        if (i > 0 && i % 12 == 0) {
          if (!next(list)) return;
        }
        const std::string entry = columns(list, 32 + 3 * static_cast<std::size_t>(i % 12), 3);
        const auto sat = satellite_of(entry, true);
        if (!sat) report("malformed satellite list", epoch);
        sats.push_back(sat);
      }
      for (const auto& sat : sats) {
        for (std::size_t k = 0; k < lines_per_sat; ++k) {
          if (!next(line)) return;
          const std::size_t count =
              std::min<std::size_t>(5, header_.types - std::min(header_.types, 5 * k));
          if (!fields_ok(line, 0, count)) report("malformed observation field", epoch, sat);
        }
      }
    }
  }

  std::istream& in_;
  Header header_;
  std::size_t number_ = 0;
  bool after_bad_epoch_ = false;
  std::vector<RinexLineProblem> problems_;
};

}  // namespace

std::vector<RinexLineProblem> check_rinex_obs_lines(std::istream& in) {
  Header header = read_header(in);
  return Checker(in, std::move(header)).run();
}

DamagedLines drop_damaged_observations(const std::string& path, std::vector<GnssEpoch>& epochs) {
  DamagedLines out;
  std::ifstream in(path);
  const std::vector<RinexLineProblem> problems = check_rinex_obs_lines(in);
  if (problems.empty()) return out;
  for (const RinexLineProblem& p : problems) {
    ++out.lines[p.what];
    if (!p.epoch || !p.sat) continue;
    // RTKLIB's epoch times and the calendar's agree to rounding.
    auto epoch = std::lower_bound(epochs.begin(), epochs.end(), p.epoch->add_ns(-1'000'000),
                                  [](const GnssEpoch& e, Time t) { return e.t < t; });
    if (epoch == epochs.end() || std::abs(diff_seconds(epoch->t, *p.epoch)) > 1e-3) continue;
    auto& obs = epoch->observations;
    const auto before = obs.size();
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const GnssObservation& o) { return o.sat == *p.sat; }),
              obs.end());
    out.observations_dropped += before - obs.size();
  }
  const RinexLineProblem& first = problems.front();
  out.message = path + ":" + std::to_string(first.line) + ": " + first.what + " (" +
                std::to_string(problems.size()) + " damaged line" +
                (problems.size() == 1 ? "" : "s") + " in the file";
  if (out.observations_dropped > 0) {
    out.message += "; " + std::to_string(out.observations_dropped) + " observations on them dropped";
  }
  out.message += ")";
  return out;
}

}  // namespace livgo::ingest
