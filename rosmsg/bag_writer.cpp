#include "rosmsg/bag_writer.hpp"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <utility>

#include "core/error.hpp"
#include "rosmsg/gnss_comm/GnssEphemMsg.h"
#include "rosmsg/gnss_comm/GnssGloEphemMsg.h"
#include "rosmsg/gnss_comm/GnssMeasMsg.h"
#include "rosmsg/gnss_comm/StampedFloat64Array.h"
#include "rosmsg/livox_ros_driver/CustomMsg.h"
#include "rosmsg/livox_ros_driver2/CustomMsg.h"

namespace livgo::rosmsg {

namespace {

// RTKLIB 2.4.3's obs codes 1..48, which gnss_comm copies as CODE_L1C ... CODE_L1Q.
constexpr const char* kCodes[] = {"",   "1C", "1P", "1W", "1Y", "1M", "1N", "1S", "1L", "1E",
                                  "1A", "1B", "1X", "1Z", "2C", "2D", "2S", "2L", "2X", "2P",
                                  "2W", "2Y", "2M", "2N", "5I", "5Q", "5X", "7I", "7Q", "7X",
                                  "6A", "6B", "6C", "6X", "6Z", "6S", "6L", "8I", "8Q", "8X",
                                  "2I", "2Q", "6I", "6Q", "3I", "3Q", "3X", "1I", "1Q"};
constexpr int kNumCodes = sizeof(kCodes) / sizeof(kCodes[0]);
constexpr std::uint8_t kCodeL2I = 40, kCodeL2Q = 41, kCodeL1I = 47, kCodeL1Q = 48;

// gnss_comm's constellation blocks (gnss_constant.hpp): first PRN 1, sizes 32/27/38/63.
constexpr std::uint32_t kNumGps = 32, kNumGlo = 27, kNumGal = 38, kNumBds = 63;

ros::Time to_ros_time(std::int64_t unix_ns, const std::string& topic) {
  constexpr std::int64_t kMaxNs =
      static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max()) * Time::kNsPerSecond;
  if (unix_ns <= 0 || unix_ns > kMaxNs) {
    throw Error("ROS bag topic " + topic + ": stamp " + std::to_string(unix_ns) +
                " ns is outside the ROS time range (0, 2^32 s)");
  }
  return ros::Time(static_cast<std::uint32_t>(unix_ns / Time::kNsPerSecond),
                   static_cast<std::uint32_t>(unix_ns % Time::kNsPerSecond));
}

gnss_comm::GnssTimeMsg to_gnss_time(Time t) {
  const WeekTow wt = t.to_week_tow();
  if (wt.week < 0) throw Error("gnss_comm time before the GPS epoch: " + t.to_iso_gpst());
  gnss_comm::GnssTimeMsg msg;
  msg.week = static_cast<std::uint32_t>(wt.week);
  msg.tow = wt.tow;
  return msg;
}

double finite_or_zero(double value) { return std::isfinite(value) ? value : 0.0; }

void put_le32(std::uint8_t* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void put_float(std::uint8_t* out, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  put_le32(out, bits);
}

sensor_msgs::PointField point_field(const std::string& name, std::uint32_t offset,
                                    std::uint8_t datatype) {
  sensor_msgs::PointField field;
  field.name = name;
  field.offset = offset;
  field.datatype = datatype;
  field.count = 1;
  return field;
}

template <class CustomMsg, class CustomPoint>
CustomMsg livox_message(const LidarScan& scan, std::int64_t stamp_unix_ns) {
  CustomMsg msg;
  msg.timebase = static_cast<std::uint64_t>(stamp_unix_ns);
  msg.point_num = static_cast<std::uint32_t>(scan.points.size());
  msg.lidar_id = 0;
  msg.points.reserve(scan.points.size());
  for (const LidarPoint& p : scan.points) {
    CustomPoint point;
    const double offset_ns = std::round(static_cast<double>(p.time_offset) * 1e9);
    point.offset_time = static_cast<std::uint32_t>(std::clamp(offset_ns, 0.0, 4294967295.0));
    point.x = p.x;
    point.y = p.y;
    point.z = p.z;
    const float intensity = std::isfinite(p.intensity) ? p.intensity : 0.f;
    point.reflectivity = static_cast<std::uint8_t>(std::clamp(std::lround(intensity), 0L, 255L));
    point.tag = p.tag;
    point.line = static_cast<std::uint8_t>(std::min<std::uint16_t>(p.ring, 255));
    msg.points.push_back(point);
  }
  return msg;
}

}  // namespace

std::int64_t ros_stamp_from_utc(Time t) { return t.to_utc_ns(); }

std::int64_t ros_stamp_from_gpst(Time t) {
  return t.ns() + Time::kGpsEpochUnixSeconds * Time::kNsPerSecond;
}

struct BagWriter::Impl {
  std::string path;
  // Held by pointer: a bag whose index could not be written (disk full) throws again from its
  // own destructor, which would terminate the program; such a bag is let go, not destroyed.
  std::unique_ptr<rosbag::Bag> owned = std::make_unique<rosbag::Bag>();
  rosbag::Bag& bag = *owned;
  bool open = false;
  std::uint64_t count = 0;
  std::map<std::string, std::uint32_t> seq;  // per topic, as a roscpp publisher numbers them

  std::uint32_t next_seq(const std::string& topic) { return seq[topic]++; }

  template <class Message>
  void write(const std::string& topic, const ros::Time& record_time, const Message& msg) {
    if (!open) throw Error(path + ": ROS bag already closed (writing " + topic + ")");
    try {
      bag.write(topic, record_time, msg);
    } catch (const rosbag::BagException& e) {
      throw Error(path + ": cannot write " + topic + " to the ROS bag: " + e.what());
    }
    ++count;
  }

  template <class Header>
  void fill_header(Header& header, const std::string& topic, std::int64_t stamp_unix_ns,
                   const std::string& frame_id) {
    header.seq = next_seq(topic);
    header.stamp = to_ros_time(stamp_unix_ns, topic);
    header.frame_id = frame_id;
  }
};

BagWriter::BagWriter(const std::string& path, BagCompression compression)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->bag.setCompression(compression == BagCompression::lz4
                                  ? rosbag::compression::LZ4
                                  : rosbag::compression::Uncompressed);
  } catch (const rosbag::BagException& e) {
    static_cast<void>(impl_->owned.release());  // see Impl::owned
    throw InputError(path, std::string("cannot open ROS bag for writing: ") + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

BagWriter::BagWriter(BagWriter&&) noexcept = default;
BagWriter& BagWriter::operator=(BagWriter&&) noexcept = default;

void BagWriter::close() {
  if (!impl_ || !impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    static_cast<void>(impl_->owned.release());
    throw Error(impl_->path + ": cannot finish the ROS bag: " + e.what());
  }
}

const std::string& BagWriter::path() const { return impl_->path; }

std::uint64_t BagWriter::message_count() const { return impl_->count; }

void BagWriter::write_imu(const std::string& topic, const ImuSample& imu,
                          std::int64_t stamp_unix_ns, const std::string& frame_id,
                          double accel_scale) {
  sensor_msgs::Imu msg;
  impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
  msg.orientation_covariance[0] = -1.0;
  msg.angular_velocity.x = imu.gyro.x();
  msg.angular_velocity.y = imu.gyro.y();
  msg.angular_velocity.z = imu.gyro.z();
  msg.linear_acceleration.x = imu.accel.x() * accel_scale;
  msg.linear_acceleration.y = imu.accel.y() * accel_scale;
  msg.linear_acceleration.z = imu.accel.z() * accel_scale;
  impl_->write(topic, msg.header.stamp, msg);
}

void BagWriter::write_livox(const std::string& topic, const LidarScan& scan,
                            std::int64_t stamp_unix_ns, bool driver2, const std::string& frame_id) {
  if (driver2) {
    auto msg = livox_message<livox_ros_driver2::CustomMsg, livox_ros_driver2::CustomPoint>(
        scan, stamp_unix_ns);
    impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
    impl_->write(topic, msg.header.stamp, msg);
  } else {
    auto msg = livox_message<livox_ros_driver::CustomMsg, livox_ros_driver::CustomPoint>(
        scan, stamp_unix_ns);
    impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
    impl_->write(topic, msg.header.stamp, msg);
  }
}

void BagWriter::write_pointcloud2(const std::string& topic, const LidarScan& scan,
                                  std::int64_t stamp_unix_ns, const std::string& frame_id) {
  constexpr std::uint32_t kPointStep = 22;
  sensor_msgs::PointCloud2 msg;
  impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
  msg.height = 1;
  msg.width = static_cast<std::uint32_t>(scan.points.size());
  msg.fields = {point_field("x", 0, sensor_msgs::PointField::FLOAT32),
                point_field("y", 4, sensor_msgs::PointField::FLOAT32),
                point_field("z", 8, sensor_msgs::PointField::FLOAT32),
                point_field("intensity", 12, sensor_msgs::PointField::FLOAT32),
                point_field("ring", 16, sensor_msgs::PointField::UINT16),
                point_field("time", 18, sensor_msgs::PointField::FLOAT32)};
  msg.is_bigendian = false;
  msg.point_step = kPointStep;
  msg.row_step = kPointStep * msg.width;
  msg.is_dense = true;
  msg.data.resize(static_cast<size_t>(msg.row_step));
  std::uint8_t* out = msg.data.data();
  for (const LidarPoint& p : scan.points) {
    put_float(out + 0, p.x);
    put_float(out + 4, p.y);
    put_float(out + 8, p.z);
    put_float(out + 12, p.intensity);
    out[16] = static_cast<std::uint8_t>(p.ring & 0xFF);
    out[17] = static_cast<std::uint8_t>(p.ring >> 8);
    put_float(out + 18, p.time_offset);
    out += kPointStep;
  }
  impl_->write(topic, msg.header.stamp, msg);
}

void BagWriter::write_compressed_image(const std::string& topic,
                                       const std::vector<std::uint8_t>& data,
                                       std::int64_t stamp_unix_ns, const std::string& format,
                                       const std::string& frame_id) {
  sensor_msgs::CompressedImage msg;
  impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
  msg.format = format;
  msg.data = data;
  impl_->write(topic, msg.header.stamp, msg);
}

std::size_t BagWriter::write_gnss_meas(const std::string& topic, const GnssEpoch& epoch,
                                       std::optional<std::int64_t> record_unix_ns) {
  gnss_comm::GnssMeasMsg msg;
  const gnss_comm::GnssTimeMsg time = to_gnss_time(epoch.t);
  std::map<std::uint32_t, size_t> index_of_sat;
  std::size_t written = 0;
  for (const GnssObservation& obs : epoch.observations) {
    const std::uint32_t sat = gnss_comm_sat_no(obs.sat);
    if (sat == 0) continue;
    auto it = index_of_sat.find(sat);
    if (it == index_of_sat.end()) {
      gnss_comm::GnssObsMsg sat_msg;
      sat_msg.time = time;
      sat_msg.sat = sat;
      msg.meas.push_back(sat_msg);
      it = index_of_sat.emplace(sat, msg.meas.size() - 1).first;
    }
    gnss_comm::GnssObsMsg& out = msg.meas[it->second];
    const bool psr_valid = std::isfinite(obs.pseudorange_m);
    const bool cp_valid = std::isfinite(obs.carrier_phase_cycles);
    std::uint8_t status = 0;
    if (psr_valid) status |= kGnssCommPsrValid;
    if (cp_valid) status |= kGnssCommCpValid;
    if (cp_valid && !(obs.lli & kLliHalfCycle)) status |= kGnssCommHalfCycleValid;
    out.freqs.push_back(obs.frequency_hz);
    out.CN0.push_back(finite_or_zero(obs.cn0_dbhz));
    out.LLI.push_back(obs.lli);
    out.code.push_back(gnss_comm_code(obs.sat.system, obs.code));
    out.psr.push_back(finite_or_zero(obs.pseudorange_m));
    out.psr_std.push_back(finite_or_zero(obs.pseudorange_std_m));
    out.cp.push_back(finite_or_zero(obs.carrier_phase_cycles));
    out.cp_std.push_back(finite_or_zero(obs.carrier_phase_std_cycles));
    out.dopp.push_back(finite_or_zero(obs.doppler_hz));
    out.dopp_std.push_back(finite_or_zero(obs.doppler_std_hz));
    out.status.push_back(status);
    ++written;
  }
  if (msg.meas.empty()) return 0;
  const std::int64_t record = record_unix_ns ? *record_unix_ns : ros_stamp_from_utc(epoch.t);
  impl_->write(topic, to_ros_time(record, topic), msg);
  return written;
}

bool BagWriter::write_ephemeris(const std::string& topic, const rtk::KeplerEphemeris& eph,
                                std::optional<std::int64_t> record_unix_ns) {
  const std::uint32_t sat = gnss_comm_sat_no(eph.sat);
  if (sat == 0 || eph.sat.system == GnssSystem::glonass) return false;
  gnss_comm::GnssEphemMsg msg;
  msg.sat = sat;
  msg.ttr = to_gnss_time(eph.ttr);
  msg.toe = to_gnss_time(eph.toe);
  msg.toc = to_gnss_time(eph.toc);
  msg.toe_tow = msg.toe.tow;
  msg.week = msg.toe.week;
  msg.iode = static_cast<std::uint32_t>(eph.iode);
  msg.iodc = static_cast<std::uint32_t>(eph.iodc);
  msg.health = static_cast<std::uint32_t>(eph.health);
  msg.code = static_cast<std::uint32_t>(eph.code);
  msg.ura = gnss_comm_ura_m(eph.sat.system, eph.ura);
  msg.A = eph.A;
  msg.e = eph.e;
  msg.i0 = eph.i0;
  msg.omg = eph.omg;
  msg.OMG0 = eph.OMG0;
  msg.M0 = eph.M0;
  msg.delta_n = eph.delta_n;
  msg.OMG_dot = eph.OMG_dot;
  msg.i_dot = eph.i_dot;
  msg.cuc = eph.cuc;
  msg.cus = eph.cus;
  msg.crc = eph.crc;
  msg.crs = eph.crs;
  msg.cic = eph.cic;
  msg.cis = eph.cis;
  msg.af0 = eph.af0;
  msg.af1 = eph.af1;
  msg.af2 = eph.af2;
  msg.tgd0 = eph.tgd0;
  msg.tgd1 = eph.tgd1;
  msg.A_dot = 0.0;
  msg.n_dot = 0.0;
  const std::int64_t record = record_unix_ns ? *record_unix_ns : ros_stamp_from_utc(eph.ttr);
  impl_->write(topic, to_ros_time(record, topic), msg);
  return true;
}

bool BagWriter::write_glonass_ephemeris(const std::string& topic, const rtk::GlonassEphemeris& eph,
                                        std::optional<std::int64_t> record_unix_ns) {
  const std::uint32_t sat = gnss_comm_sat_no(eph.sat);
  if (sat == 0 || eph.sat.system != GnssSystem::glonass) return false;
  gnss_comm::GnssGloEphemMsg msg;
  msg.sat = sat;
  msg.ttr = to_gnss_time(eph.tof);
  msg.toe = to_gnss_time(eph.toe);
  msg.freqo = eph.frequency_channel;
  msg.iode = static_cast<std::uint32_t>(eph.iode);
  msg.health = static_cast<std::uint32_t>(eph.health);
  msg.age = static_cast<std::uint32_t>(eph.age);
  msg.ura = gnss_comm_ura_m(GnssSystem::glonass, eph.ura);
  msg.pos_x = eph.position.x();
  msg.pos_y = eph.position.y();
  msg.pos_z = eph.position.z();
  msg.vel_x = eph.velocity.x();
  msg.vel_y = eph.velocity.y();
  msg.vel_z = eph.velocity.z();
  msg.acc_x = eph.acceleration.x();
  msg.acc_y = eph.acceleration.y();
  msg.acc_z = eph.acceleration.z();
  msg.tau_n = eph.tau_n;
  msg.gamma = eph.gamma;
  msg.delta_tau_n = eph.delta_tau_n;
  const std::int64_t record = record_unix_ns ? *record_unix_ns : ros_stamp_from_utc(eph.tof);
  impl_->write(topic, to_ros_time(record, topic), msg);
  return true;
}

void BagWriter::write_iono(const std::string& topic, const rtk::KlobucharParameters& klobuchar,
                           std::int64_t stamp_unix_ns) {
  gnss_comm::StampedFloat64Array msg;
  impl_->fill_header(msg.header, topic, stamp_unix_ns, "");
  msg.data.assign(std::begin(klobuchar.alpha), std::end(klobuchar.alpha));
  msg.data.insert(msg.data.end(), std::begin(klobuchar.beta), std::end(klobuchar.beta));
  impl_->write(topic, msg.header.stamp, msg);
}

void BagWriter::write_navsatfix(const std::string& topic, double latitude_deg, double longitude_deg,
                                double height_m, std::int64_t stamp_unix_ns, std::int8_t status,
                                std::uint16_t service, const std::string& frame_id) {
  sensor_msgs::NavSatFix msg;
  impl_->fill_header(msg.header, topic, stamp_unix_ns, frame_id);
  msg.status.status = status;
  msg.status.service = service;
  msg.latitude = latitude_deg;
  msg.longitude = longitude_deg;
  msg.altitude = height_m;
  msg.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
  impl_->write(topic, msg.header.stamp, msg);
}

// ---- gnss_comm conventions ------------------------------------------------------------------

std::uint32_t gnss_comm_sat_no(SatelliteId sat) {
  const std::uint32_t prn = sat.prn;
  if (prn == 0) return 0;
  switch (sat.system) {
    case GnssSystem::gps:
      return prn <= kNumGps ? prn : 0;
    case GnssSystem::glonass:
      return prn <= kNumGlo ? kNumGps + prn : 0;
    case GnssSystem::galileo:
      return prn <= kNumGal ? kNumGps + kNumGlo + prn : 0;
    case GnssSystem::beidou:
      return prn <= kNumBds ? kNumGps + kNumGlo + kNumGal + prn : 0;
    case GnssSystem::qzss:
    case GnssSystem::sbas:
    case GnssSystem::irnss:
      return 0;
  }
  return 0;
}

std::optional<SatelliteId> satellite_from_gnss_comm(std::uint32_t sat_no) {
  std::uint32_t n = sat_no;
  if (n == 0) return std::nullopt;
  if (n <= kNumGps) return SatelliteId{GnssSystem::gps, static_cast<std::uint8_t>(n)};
  n -= kNumGps;
  if (n <= kNumGlo) return SatelliteId{GnssSystem::glonass, static_cast<std::uint8_t>(n)};
  n -= kNumGlo;
  if (n <= kNumGal) return SatelliteId{GnssSystem::galileo, static_cast<std::uint8_t>(n)};
  n -= kNumGal;
  if (n <= kNumBds) return SatelliteId{GnssSystem::beidou, static_cast<std::uint8_t>(n)};
  return std::nullopt;
}

std::uint8_t gnss_comm_code(GnssSystem system, std::array<char, 2> rinex_code) {
  const std::string code(rinex_code.begin(), rinex_code.end());
  if (system == GnssSystem::beidou) {
    if (code == "2I" || code == "1I") return kCodeL1I;
    if (code == "2Q" || code == "1Q") return kCodeL1Q;
  }
  for (int i = 1; i < kNumCodes; ++i) {
    if (code == kCodes[i]) return static_cast<std::uint8_t>(i);
  }
  return 0;
}

std::optional<std::array<char, 2>> rinex_code_from_gnss_comm(GnssSystem system, std::uint8_t code) {
  if (code == 0 || code >= kNumCodes) return std::nullopt;
  if (system == GnssSystem::beidou) {
    if (code == kCodeL1I || code == kCodeL2I) return std::array<char, 2>{{'2', 'I'}};
    if (code == kCodeL1Q || code == kCodeL2Q) return std::array<char, 2>{{'2', 'Q'}};
  }
  return std::array<char, 2>{{kCodes[code][0], kCodes[code][1]}};
}

double gnss_comm_ura_m(GnssSystem system, int i) {
  switch (system) {
    case GnssSystem::galileo:  // SISA (ublox_driver decode_GAL_ephem)
      if (i < 0) return -1.0;
      if (i < 50) return 0.01 * i;
      if (i < 75) return 0.5 + 0.02 * (i - 50);
      if (i < 100) return 1.0 + 0.04 * (i - 75);
      if (i < 125) return 2.0 + 0.16 * (i - 100);
      return -1.0;
    case GnssSystem::glonass:  // F_T (ublox_driver decode_GLO_ephem)
      if (i < 0) return -1.0;
      if (i == 2) return 2.5;
      if (i < 5) return i + 1.0;
      if (i == 5) return 7.0;
      if (i < 10) return 10.0 + (i - 6) * 2.0;
      if (i < 15) return static_cast<double>(1 << (i - 5));
      return -1.0;
    default:  // GPS/BeiDou URA index (ublox_driver decode_GPS_ephem / decode_BDS_*)
      if (i < 0) return -1.0;
      if (i < 6) return std::pow(2.0, i / 2.0 + 1.0);
      return std::ldexp(1.0, std::min(i, 62) - 2);
  }
}

int ura_index_from_gnss_comm(GnssSystem system, double ura_m) {
  const int max_index = system == GnssSystem::galileo ? 255 : 15;
  if (!(ura_m >= 0.0)) return max_index;
  int best = 0;
  double best_error = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= max_index; ++i) {
    const double value = gnss_comm_ura_m(system, i);
    if (value < 0.0) continue;
    const double error = std::abs(value - ura_m);
    if (error < best_error) {
      best_error = error;
      best = i;
    }
  }
  return best;
}

}  // namespace livgo::rosmsg
