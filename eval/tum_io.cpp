#include "eval/tum_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>

#include "core/error.hpp"

namespace livgo::eval {

namespace {

constexpr const char* kOriginTag = "# livgo enu origin:";

std::optional<double> parse_double(const std::string& token) {
  double value = 0.0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// "[-]DIGITS[.DIGITS]" exactly into ns (rounded at the 10th decimal); anything else (exponent
// notation) through a double, which is what the rest of the TUM world writes at worst.
std::optional<int64_t> parse_time_ns(const std::string& token) {
  size_t i = 0;
  const bool negative = !token.empty() && token[0] == '-';
  if (negative || (!token.empty() && token[0] == '+')) i = 1;
  int64_t seconds = 0;
  size_t int_digits = 0;
  for (; i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]));
       ++i, ++int_digits) {
    seconds = seconds * 10 + (token[i] - '0');
    if (seconds > 9'000'000'000LL) return std::nullopt;  // beyond the int64 ns range (292 y)
  }
  int64_t frac_ns = 0;
  int frac_digits = 0;
  bool round_up = false;
  if (i < token.size() && token[i] == '.') {
    for (++i; i < token.size() && std::isdigit(static_cast<unsigned char>(token[i])); ++i) {
      if (frac_digits < 9) {
        frac_ns = frac_ns * 10 + (token[i] - '0');
      } else if (frac_digits == 9) {
        round_up = token[i] >= '5';
      }
      ++frac_digits;
    }
  }
  if (i != token.size() || (int_digits == 0 && frac_digits == 0)) {
    const auto value = parse_double(token);
    if (!value || std::fabs(*value) > 9.0e9) return std::nullopt;
    return Time::from_seconds(*value).ns();
  }
  for (int d = std::min(frac_digits, 9); d < 9; ++d) frac_ns *= 10;
  const int64_t ns = seconds * Time::kNsPerSecond + frac_ns + (round_up ? 1 : 0);
  return negative ? -ns : ns;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> fields;
  for (std::string field; in >> field;) fields.push_back(field);
  return fields;
}

std::string at_line(const std::string& source, size_t line_number) {
  return source + ":" + std::to_string(line_number);
}

geo::Geodetic parse_origin(const std::string& line, const std::string& where) {
  const auto fields = split_fields(line.substr(line.find(':') + 1));
  std::vector<double> values;
  for (const auto& f : fields) {
    const auto v = parse_double(f);
    if (!v) break;
    values.push_back(*v);
  }
  if (fields.size() != 3 || values.size() != 3 || std::fabs(values[0]) > 90.0 ||
      std::fabs(values[1]) > 360.0) {
    throw InputError(where, "malformed origin comment, expected '" + std::string(kOriginTag) +
                                " LAT LON H' (degrees, degrees, metres)");
  }
  return geo::Geodetic{values[0], values[1], values[2]};
}

StampedPose parse_pose(const std::vector<std::string>& fields, const std::string& where) {
  if (fields.size() != 8) {
    throw InputError(
        where, "expected 8 fields 't x y z qx qy qz qw', found " + std::to_string(fields.size()));
  }
  StampedPose pose;
  const auto ns = parse_time_ns(fields[0]);
  if (!ns) throw InputError(where, "time '" + fields[0] + "' is not a number");
  pose.time = Time::from_ns(*ns);
  double v[7];
  for (int k = 0; k < 7; ++k) {
    const auto value = parse_double(fields[k + 1]);
    if (!value) {
      throw InputError(where, "field " + std::to_string(k + 2) + " '" + fields[k + 1] +
                                  "' is not a finite number");
    }
    v[k] = *value;
  }
  pose.position = Eigen::Vector3d(v[0], v[1], v[2]);
  // TUM order is qx qy qz qw; Eigen's constructor takes w first.
  pose.orientation = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
  const double norm = pose.orientation.norm();
  if (!(norm > 1e-6)) throw InputError(where, "quaternion has zero length");
  pose.orientation.normalize();
  return pose;
}

// Seconds with all nine decimals, from the integer ns (no double rounding).
std::string format_time(Time t) {
  const int64_t ns = t.ns();
  const uint64_t magnitude = ns < 0 ? uint64_t(0) - static_cast<uint64_t>(ns) : uint64_t(ns);
  char text[40];
  std::snprintf(text, sizeof(text), "%s%llu.%09llu", ns < 0 ? "-" : "",
                static_cast<unsigned long long>(magnitude / Time::kNsPerSecond),
                static_cast<unsigned long long>(magnitude % Time::kNsPerSecond));
  return text;
}

bool is_blank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

std::string trim_left(const std::string& line) {
  const size_t start = line.find_first_not_of(" \t");
  return start == std::string::npos ? std::string() : line.substr(start);
}

}  // namespace

Eigen::Isometry3d StampedPose::pose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = orientation.toRotationMatrix();
  T.translation() = position;
  return T;
}

Trajectory parse_tum(std::istream& in, const std::string& source_name) {
  Trajectory trajectory;
  size_t line_number = 0, previous_line = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++line_number;
    if (is_blank(raw)) continue;
    const std::string line = trim_left(raw);
    const std::string where = at_line(source_name, line_number);
    if (line[0] == '#') {
      if (line.rfind(kOriginTag, 0) == 0) trajectory.enu_origin = parse_origin(line, where);
      continue;
    }
    StampedPose pose = parse_pose(split_fields(line), where);
    if (!trajectory.poses.empty() && pose.time <= trajectory.poses.back().time) {
      throw InputError(where, "time " + format_time(pose.time) +
                                  " is not after the previous pose's (line " +
                                  std::to_string(previous_line) + ")");
    }
    trajectory.poses.push_back(pose);
    previous_line = line_number;
  }
  if (in.bad()) throw InputError(source_name, "read error");
  if (trajectory.poses.empty()) throw InputError(source_name, "no pose in the file");
  return trajectory;
}

Trajectory read_tum(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open");
  return parse_tum(in, path);
}

void write_tum(std::ostream& out, const Trajectory& trajectory) {
  char text[256];
  if (trajectory.enu_origin) {
    const geo::Geodetic& o = *trajectory.enu_origin;
    std::snprintf(text, sizeof(text), "%s %.9f %.9f %.4f\n", kOriginTag, o.latitude_deg,
                  o.longitude_deg, o.height_m);
    out << text;
  }
  out << "# time (GPS seconds since 1980-01-06) x y z qx qy qz qw\n";
  for (const StampedPose& p : trajectory.poses) {
    const Eigen::Quaterniond& q = p.orientation;
    std::snprintf(text, sizeof(text), " %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", p.position.x(),
                  p.position.y(), p.position.z(), q.x(), q.y(), q.z(), q.w());
    out << format_time(p.time) << text;
  }
}

void write_tum(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write");
  write_tum(out, trajectory);
  out.flush();
  if (!out) throw Error(path + ": write failed");
}

}  // namespace livgo::eval
