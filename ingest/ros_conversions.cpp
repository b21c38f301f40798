#include "ingest/ros_conversions.hpp"

#include <sensor_msgs/PointField.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rtklib/navigation.hpp"
#include "rosmsg/bag_writer.hpp"

namespace livgo::ingest {

namespace {

constexpr double kStandardGravity = 9.80665;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A point time further than this from its scan's stamp is not a time (a field misread).
constexpr double kMaxPointOffsetS = 3600.0;

bool finite3(double x, double y, double z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

template <class CustomMsg>
std::optional<LidarScan> livox_scan(const CustomMsg& msg, double bag_to_gps_s,
                                    ConversionNotes& notes) {
  LidarScan scan;
  scan.start = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  scan.points.reserve(msg.points.size());
  for (const auto& p : msg.points) {
    if (!finite3(p.x, p.y, p.z)) {
      notes.remove("non-finite point");
      continue;
    }
    LidarPoint out;
    out.x = p.x;
    out.y = p.y;
    out.z = p.z;
    out.intensity = static_cast<float>(p.reflectivity);
    out.time_offset = static_cast<float>(static_cast<double>(p.offset_time) * 1e-9);
    out.ring = p.line;
    out.tag = p.tag;
    scan.points.push_back(out);
  }
  if (msg.point_num != msg.points.size()) notes.remove("point_num differs from points", 1);
  if (scan.points.empty()) {
    notes.rejected = "empty scan";
    return std::nullopt;
  }
  return scan;
}

// One PointCloud2 field, read as double whatever its datatype.
struct FieldReader {
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  bool big_endian = false;

  static std::size_t size_of(std::uint8_t datatype) {
    switch (datatype) {
      case sensor_msgs::PointField::INT8:
      case sensor_msgs::PointField::UINT8:
        return 1;
      case sensor_msgs::PointField::INT16:
      case sensor_msgs::PointField::UINT16:
        return 2;
      case sensor_msgs::PointField::INT32:
      case sensor_msgs::PointField::UINT32:
      case sensor_msgs::PointField::FLOAT32:
        return 4;
      case sensor_msgs::PointField::FLOAT64:
        return 8;
      default:
        return 0;
    }
  }
  bool is_integer() const {
    return datatype != sensor_msgs::PointField::FLOAT32 &&
           datatype != sensor_msgs::PointField::FLOAT64;
  }

  double read(const std::uint8_t* point) const {
    std::uint8_t bytes[8];
    const std::size_t n = size_of(datatype);
    std::memcpy(bytes, point + offset, n);
    if (big_endian) std::reverse(bytes, bytes + n);
    switch (datatype) {
      case sensor_msgs::PointField::INT8: {
        std::int8_t v;
        std::memcpy(&v, bytes, 1);
        return v;
      }
      case sensor_msgs::PointField::UINT8:
        return bytes[0];
      case sensor_msgs::PointField::INT16: {
        std::int16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case sensor_msgs::PointField::UINT16: {
        std::uint16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case sensor_msgs::PointField::INT32: {
        std::int32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case sensor_msgs::PointField::UINT32: {
        std::uint32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case sensor_msgs::PointField::FLOAT32: {
        float v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      default: {
        double v;
        std::memcpy(&v, bytes, 8);
        return v;
      }
    }
  }
};

// The first of `names` present with a valid datatype that fits inside point_step.
std::optional<FieldReader> find_field(const sensor_msgs::PointCloud2& msg,
                                      std::initializer_list<const char*> names,
                                      std::string* found_name = nullptr) {
  for (const char* name : names) {
    for (const auto& f : msg.fields) {
      if (f.name != name) continue;
      const std::size_t size = FieldReader::size_of(f.datatype);
      if (size == 0 || static_cast<std::uint64_t>(f.offset) + size > msg.point_step) continue;
      if (found_name) *found_name = name;
      return FieldReader{f.offset, f.datatype, msg.is_bigendian != 0};
    }
  }
  return std::nullopt;
}

}  // namespace

Time gps_from_bag_stamp_ns(std::int64_t unix_ns, double bag_to_gps_s) {
  return Time::from_ns(unix_ns - Time::kGpsEpochUnixSeconds * Time::kNsPerSecond +
                       std::llround(bag_to_gps_s * 1e9));
}

Time gps_from_bag_stamp(const ros::Time& stamp, double bag_to_gps_s) {
  return gps_from_bag_stamp_ns(
      static_cast<std::int64_t>(stamp.sec) * Time::kNsPerSecond + stamp.nsec, bag_to_gps_s);
}

std::optional<LidarScan> lidar_from_livox(const livox_ros_driver::CustomMsg& msg,
                                          double bag_to_gps_s, ConversionNotes& notes) {
  return livox_scan(msg, bag_to_gps_s, notes);
}

std::optional<LidarScan> lidar_from_livox(const livox_ros_driver2::CustomMsg& msg,
                                          double bag_to_gps_s, ConversionNotes& notes) {
  return livox_scan(msg, bag_to_gps_s, notes);
}

std::optional<LidarScan> lidar_from_pointcloud2(const sensor_msgs::PointCloud2& msg,
                                                double bag_to_gps_s, ConversionNotes& notes) {
  const auto x = find_field(msg, {"x"});
  const auto y = find_field(msg, {"y"});
  const auto z = find_field(msg, {"z"});
  if (!x || !y || !z) {
    notes.rejected = "PointCloud2 without x/y/z fields";
    return std::nullopt;
  }
  const std::uint64_t num_points = static_cast<std::uint64_t>(msg.width) * msg.height;
  if (msg.point_step == 0 || num_points == 0) {
    notes.rejected = "empty scan";
    return std::nullopt;
  }
  // Every row must lie inside data: rows are row_step apart, each holds width points.
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(msg.width) * msg.point_step;
  if (msg.row_step < row_bytes ||
      static_cast<std::uint64_t>(msg.row_step) * (msg.height - 1) + row_bytes > msg.data.size()) {
    notes.rejected = "PointCloud2 data shorter than width x height x point_step";
    return std::nullopt;
  }
  const auto intensity = find_field(msg, {"intensity", "reflectivity"});
  const auto ring = find_field(msg, {"ring", "line", "channel"});
  std::string time_name;
  const auto time = find_field(msg, {"time", "t", "offset_time", "timestamp"}, &time_name);
  if (!time) notes.remove("no per-point time", num_points);

  const std::int64_t stamp_ns =
      static_cast<std::int64_t>(msg.header.stamp.sec) * Time::kNsPerSecond + msg.header.stamp.nsec;
  std::vector<LidarPoint> points;
  std::vector<double> offsets;  // seconds after header.stamp
  points.reserve(num_points);
  offsets.reserve(num_points);
  for (std::uint32_t row = 0; row < msg.height; ++row) {
    const std::uint8_t* p = msg.data.data() + static_cast<std::size_t>(row) * msg.row_step;
    for (std::uint32_t col = 0; col < msg.width; ++col, p += msg.point_step) {
      const double px = x->read(p), py = y->read(p), pz = z->read(p);
      double offset = 0.0;
      if (time) {
        const double v = time->read(p);
        if (time_name == "timestamp" && v > 1e15) {
          offset = (v - static_cast<double>(stamp_ns)) * 1e-9;
        } else if (time_name == "timestamp" && v > 1e8) {
          offset = v - static_cast<double>(stamp_ns) * 1e-9;
        } else {
          offset = time->is_integer() ? v * 1e-9 : v;
        }
      }
      const double value = intensity ? intensity->read(p) : 0.0;
      // float64 fields may hold values no float can (they would become inf).
      constexpr double kMaxFloat = std::numeric_limits<float>::max();
      if (!finite3(px, py, pz) || !std::isfinite(offset) || !std::isfinite(value) ||
          std::abs(px) > kMaxFloat || std::abs(py) > kMaxFloat || std::abs(pz) > kMaxFloat ||
          std::abs(value) > kMaxFloat || std::abs(offset) > kMaxPointOffsetS) {
        notes.remove("non-finite point");
        continue;
      }
      LidarPoint out;
      out.x = static_cast<float>(px);
      out.y = static_cast<float>(py);
      out.z = static_cast<float>(pz);
      out.intensity = static_cast<float>(value);
      if (ring) out.ring = static_cast<std::uint16_t>(std::clamp(ring->read(p), 0.0, 65535.0));
      points.push_back(out);
      offsets.push_back(offset);
    }
  }
  if (points.empty()) {
    notes.rejected = "empty scan";
    return std::nullopt;
  }
  // Offsets are kept as given when none is negative, so that float times round-trip exactly.
  const double earliest = std::min(0.0, *std::min_element(offsets.begin(), offsets.end()));
  const std::int64_t shift_ns = std::llround(earliest * 1e9);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double relative = shift_ns == 0 ? offsets[i] : offsets[i] - shift_ns * 1e-9;
    points[i].time_offset = static_cast<float>(std::max(0.0, relative));
  }
  LidarScan scan;
  scan.start = gps_from_bag_stamp_ns(stamp_ns + shift_ns, bag_to_gps_s);
  scan.points = std::move(points);
  return scan;
}

std::optional<ImuSample> imu_from_ros(const sensor_msgs::Imu& msg, double bag_to_gps_s,
                                      double accel_scale_value, ConversionNotes& notes) {
  const auto& w = msg.angular_velocity;
  const auto& a = msg.linear_acceleration;
  if (!finite3(w.x, w.y, w.z) || !finite3(a.x, a.y, a.z)) {
    notes.rejected = "non-finite IMU value";
    return std::nullopt;
  }
  ImuSample s;
  s.t = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  s.gyro = Eigen::Vector3d(w.x, w.y, w.z);
  s.accel = Eigen::Vector3d(a.x, a.y, a.z) * accel_scale_value;
  return s;
}

std::optional<AccelUnit> detect_accel_unit(const std::vector<Eigen::Vector3d>& raw_accel) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& a : raw_accel) {
    if (!a.allFinite()) continue;
    sum += a;
    ++n;
  }
  if (n == 0) return std::nullopt;
  const double norm = (sum / static_cast<double>(n)).norm();
  if (norm > 0.7 && norm < 1.4) return AccelUnit::g;
  if (norm > 0.7 * kStandardGravity && norm < 1.4 * kStandardGravity) return AccelUnit::mps2;
  return std::nullopt;
}

double accel_scale(AccelUnit unit) { return unit == AccelUnit::g ? kStandardGravity : 1.0; }

std::optional<Image> image_from_ros(const sensor_msgs::Image& msg, double bag_to_gps_s,
                                    ConversionNotes& notes) {
  Image image;
  if (msg.encoding == "mono8" || msg.encoding == "8UC1") {
    image.encoding = PixelEncoding::mono8;
  } else if (msg.encoding == "rgb8") {
    image.encoding = PixelEncoding::rgb8;
  } else if (msg.encoding == "bgr8" || msg.encoding == "8UC3") {
    image.encoding = PixelEncoding::bgr8;
  } else {
    notes.rejected = "unsupported image encoding '" + msg.encoding + "'";
    return std::nullopt;
  }
  if (msg.width == 0 || msg.height == 0) {
    notes.rejected = "zero-size image";
    return std::nullopt;
  }
  const std::uint64_t row = static_cast<std::uint64_t>(msg.width) * bytes_per_pixel(image.encoding);
  if (msg.width > 1u << 16 || msg.height > 1u << 16 || msg.step < row ||
      static_cast<std::uint64_t>(msg.step) * (msg.height - 1) + row > msg.data.size()) {
    notes.rejected = "image data shorter than height x step";
    return std::nullopt;
  }
  image.t = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  image.width = static_cast<int>(msg.width);
  image.height = static_cast<int>(msg.height);
  image.pixels.resize(row * msg.height);
  for (std::uint32_t r = 0; r < msg.height; ++r) {
    std::memcpy(image.pixels.data() + r * row, msg.data.data() + std::size_t{r} * msg.step, row);
  }
  return image;
}

std::optional<Image> image_from_compressed(const sensor_msgs::CompressedImage& msg,
                                           double bag_to_gps_s, ConversionNotes& notes) {
  if (msg.data.empty()) {
    notes.rejected = "zero-size image";
    return std::nullopt;
  }
  if (msg.data.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    notes.rejected = "compressed image too large";
    return std::nullopt;
  }
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(msg.data.size()), CV_8UC1,
                         const_cast<std::uint8_t*>(msg.data.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty() || decoded.rows <= 0 || decoded.cols <= 0) {
    notes.rejected = "undecodable image (format '" + msg.format + "')";
    return std::nullopt;
  }
  if (decoded.depth() != CV_8U) {
    notes.rejected = "unsupported image depth (not 8 bit)";
    return std::nullopt;
  }
  Image image;
  if (decoded.channels() == 1) {
    image.encoding = PixelEncoding::mono8;
  } else if (decoded.channels() == 3) {
    image.encoding = PixelEncoding::bgr8;
  } else if (decoded.channels() == 4) {
    cv::cvtColor(decoded, decoded, cv::COLOR_BGRA2BGR);
    image.encoding = PixelEncoding::bgr8;
  } else {
    notes.rejected = "unsupported number of image channels";
    return std::nullopt;
  }
  if (!decoded.isContinuous()) decoded = decoded.clone();
  image.t = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  image.width = decoded.cols;
  image.height = decoded.rows;
  image.pixels.assign(decoded.data, decoded.data + decoded.total() * decoded.elemSize());
  return image;
}

std::optional<GnssEpoch> epoch_from_gnss_comm(const gnss_comm::GnssMeasMsg& msg,
                                              ConversionNotes& notes) {
  GnssEpoch epoch;
  bool have_time = false;
  for (const auto& sat_msg : msg.meas) {
    const auto sat = rosmsg::satellite_from_gnss_comm(sat_msg.sat);
    const std::size_t n = sat_msg.freqs.size();
    if (!sat) {
      notes.remove("unknown satellite number", std::max<std::size_t>(n, 1));
      continue;
    }
    if (sat_msg.CN0.size() != n || sat_msg.LLI.size() != n || sat_msg.code.size() != n ||
        sat_msg.psr.size() != n || sat_msg.psr_std.size() != n || sat_msg.cp.size() != n ||
        sat_msg.cp_std.size() != n || sat_msg.dopp.size() != n || sat_msg.dopp_std.size() != n ||
        sat_msg.status.size() != n) {
      notes.remove("signal arrays of different lengths", std::max<std::size_t>(n, 1));
      continue;
    }
    if (!std::isfinite(sat_msg.time.tow) || sat_msg.time.tow < 0 || sat_msg.time.tow > 604800 ||
        sat_msg.time.week > 100000) {
      notes.remove("invalid observation time", std::max<std::size_t>(n, 1));
      continue;
    }
    const Time t = Time::from_week_tow(static_cast<int>(sat_msg.time.week), sat_msg.time.tow);
    if (!have_time) {
      epoch.t = t;
      have_time = true;
    } else if (t != epoch.t) {
      notes.remove("satellite time differs from the epoch", n);
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto code = rosmsg::rinex_code_from_gnss_comm(sat->system, sat_msg.code[i]);
      if (!code) {
        notes.remove("unknown signal code");
        continue;
      }
      GnssObservation obs;
      obs.sat = *sat;
      obs.code = *code;
      obs.frequency_hz = sat_msg.freqs[i];
      const std::uint8_t status = sat_msg.status[i];
      const auto finite_or_nan = [](double v) { return std::isfinite(v) ? v : kNaN; };
      const auto positive_or_nan = [](double v) { return std::isfinite(v) && v > 0 ? v : kNaN; };
      obs.pseudorange_m =
          (status & rosmsg::kGnssCommPsrValid) ? finite_or_nan(sat_msg.psr[i]) : kNaN;
      obs.carrier_phase_cycles =
          (status & rosmsg::kGnssCommCpValid) ? finite_or_nan(sat_msg.cp[i]) : kNaN;
      // gnss_comm has no validity flag for Doppler: 0 is a measurement (see core/gnss.hpp).
      obs.doppler_hz = finite_or_nan(sat_msg.dopp[i]);
      // A C/N0 or standard deviation of 0 means "not given" in gnss_comm.
      obs.cn0_dbhz = positive_or_nan(sat_msg.CN0[i]);
      obs.pseudorange_std_m = positive_or_nan(sat_msg.psr_std[i]);
      obs.carrier_phase_std_cycles = positive_or_nan(sat_msg.cp_std[i]);
      obs.doppler_std_hz = positive_or_nan(sat_msg.dopp_std[i]);
      obs.lli = sat_msg.LLI[i] & (kLliSlip | kLliHalfCycle);
      if ((status & rosmsg::kGnssCommCpValid) && !(status & rosmsg::kGnssCommHalfCycleValid)) {
        obs.lli |= kLliHalfCycle;
      }
      if (!std::isfinite(obs.frequency_hz) || obs.frequency_hz <= 0) {
        notes.remove("invalid carrier frequency");
        continue;
      }
      epoch.observations.push_back(obs);
    }
  }
  if (epoch.observations.empty()) {
    notes.rejected = "GNSS epoch without usable observations";
    return std::nullopt;
  }
  return epoch;
}

namespace {

bool valid_gnss_time(const gnss_comm::GnssTimeMsg& t) {
  return std::isfinite(t.tow) && t.tow >= 0 && t.tow <= 604800 && t.week < 100000;
}

Time from_gnss_time(const gnss_comm::GnssTimeMsg& t) {
  return Time::from_week_tow(static_cast<int>(t.week), t.tow);
}

}  // namespace

std::optional<rtk::KeplerEphemeris> ephemeris_from_gnss_comm(const gnss_comm::GnssEphemMsg& msg,
                                                             ConversionNotes& notes) {
  const auto sat = rosmsg::satellite_from_gnss_comm(msg.sat);
  if (!sat || sat->system == GnssSystem::glonass) {
    notes.rejected = "ephemeris of unknown satellite number " + std::to_string(msg.sat);
    return std::nullopt;
  }
  if (!valid_gnss_time(msg.ttr) || !valid_gnss_time(msg.toe) || !valid_gnss_time(msg.toc)) {
    notes.rejected = "ephemeris with invalid time";
    return std::nullopt;
  }
  const double values[] = {msg.A,       msg.e,     msg.i0,  msg.omg, msg.OMG0, msg.M0,  msg.delta_n,
                           msg.OMG_dot, msg.i_dot, msg.cuc, msg.cus, msg.crc,  msg.crs, msg.cic,
                           msg.cis,     msg.af0,   msg.af1, msg.af2, msg.tgd0, msg.tgd1};
  for (double v : values) {
    if (!std::isfinite(v)) {
      notes.rejected = "ephemeris with non-finite parameters";
      return std::nullopt;
    }
  }
  rtk::KeplerEphemeris eph;
  eph.sat = *sat;
  eph.ttr = from_gnss_time(msg.ttr);
  eph.toe = from_gnss_time(msg.toe);
  eph.toc = from_gnss_time(msg.toc);
  const WeekTow wt = rtk::ephemeris_week_tow(sat->system, eph.toe);
  eph.week = wt.week;
  eph.toe_tow = wt.tow;
  eph.iode = static_cast<int>(msg.iode);
  eph.iodc = static_cast<int>(msg.iodc);
  eph.health = static_cast<int>(msg.health);
  eph.code = static_cast<int>(msg.code);
  eph.ura = rosmsg::ura_index_from_gnss_comm(sat->system, msg.ura);
  eph.A = msg.A;
  eph.e = msg.e;
  eph.i0 = msg.i0;
  eph.omg = msg.omg;
  eph.OMG0 = msg.OMG0;
  eph.M0 = msg.M0;
  eph.delta_n = msg.delta_n;
  eph.OMG_dot = msg.OMG_dot;
  eph.i_dot = msg.i_dot;
  eph.cuc = msg.cuc;
  eph.cus = msg.cus;
  eph.crc = msg.crc;
  eph.crs = msg.crs;
  eph.cic = msg.cic;
  eph.cis = msg.cis;
  eph.af0 = msg.af0;
  eph.af1 = msg.af1;
  eph.af2 = msg.af2;
  eph.tgd0 = msg.tgd0;
  eph.tgd1 = msg.tgd1;
  return eph;
}

std::optional<rtk::GlonassEphemeris> glonass_ephemeris_from_gnss_comm(
    const gnss_comm::GnssGloEphemMsg& msg, ConversionNotes& notes) {
  const auto sat = rosmsg::satellite_from_gnss_comm(msg.sat);
  if (!sat || sat->system != GnssSystem::glonass) {
    notes.rejected = "GLONASS ephemeris of non-GLONASS satellite number " + std::to_string(msg.sat);
    return std::nullopt;
  }
  if (!valid_gnss_time(msg.ttr) || !valid_gnss_time(msg.toe)) {
    notes.rejected = "ephemeris with invalid time";
    return std::nullopt;
  }
  if (msg.freqo < -7 || msg.freqo > 6) {
    notes.rejected = "GLONASS frequency channel outside [-7, 6]";
    return std::nullopt;
  }
  const double values[] = {msg.pos_x, msg.pos_y, msg.pos_z, msg.vel_x, msg.vel_y, msg.vel_z,
                           msg.acc_x, msg.acc_y, msg.acc_z, msg.tau_n, msg.gamma, msg.delta_tau_n};
  for (double v : values) {
    if (!std::isfinite(v)) {
      notes.rejected = "ephemeris with non-finite parameters";
      return std::nullopt;
    }
  }
  rtk::GlonassEphemeris eph;
  eph.sat = *sat;
  eph.tof = from_gnss_time(msg.ttr);
  eph.toe = from_gnss_time(msg.toe);
  eph.frequency_channel = msg.freqo;
  eph.iode = static_cast<int>(msg.iode);
  eph.health = static_cast<int>(msg.health);
  eph.age = static_cast<int>(msg.age);
  eph.ura = rosmsg::ura_index_from_gnss_comm(GnssSystem::glonass, msg.ura);
  eph.position = Eigen::Vector3d(msg.pos_x, msg.pos_y, msg.pos_z);
  eph.velocity = Eigen::Vector3d(msg.vel_x, msg.vel_y, msg.vel_z);
  eph.acceleration = Eigen::Vector3d(msg.acc_x, msg.acc_y, msg.acc_z);
  eph.tau_n = msg.tau_n;
  eph.gamma = msg.gamma;
  eph.delta_tau_n = msg.delta_tau_n;
  return eph;
}

std::optional<IonoParameters> iono_from_gnss_comm(const gnss_comm::StampedFloat64Array& msg,
                                                  double bag_to_gps_s, ConversionNotes& notes) {
  if (msg.data.size() != 8) {
    notes.rejected = "iono parameters with " + std::to_string(msg.data.size()) + " values, not 8";
    return std::nullopt;
  }
  IonoParameters iono;
  iono.t = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  for (int i = 0; i < 4; ++i) {
    iono.klobuchar.alpha[i] = msg.data[static_cast<std::size_t>(i)];
    iono.klobuchar.beta[i] = msg.data[static_cast<std::size_t>(i) + 4];
  }
  for (double v : msg.data) {
    if (!std::isfinite(v)) {
      notes.rejected = "non-finite iono parameters";
      return std::nullopt;
    }
  }
  return iono;
}

std::optional<NavSatFix> fix_from_ros(const sensor_msgs::NavSatFix& msg, double bag_to_gps_s,
                                      ConversionNotes& notes) {
  if (!finite3(msg.latitude, msg.longitude, msg.altitude) || std::abs(msg.latitude) > 90.0 ||
      std::abs(msg.longitude) > 360.0) {
    notes.rejected = "NavSatFix without a valid position";
    return std::nullopt;
  }
  NavSatFix fix;
  fix.t = gps_from_bag_stamp(msg.header.stamp, bag_to_gps_s);
  fix.latitude_deg = msg.latitude;
  fix.longitude_deg = msg.longitude;
  fix.height_m = msg.altitude;
  fix.status = msg.status.status;
  fix.service = msg.status.service;
  return fix;
}

}  // namespace livgo::ingest
