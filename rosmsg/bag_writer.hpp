#pragma once
// Writing ROS1 bags in the M3DGR layout: Livox CustomMsg (livox_ros_driver / livox_ros_driver2)
// or Velodyne-style PointCloud2, sensor_msgs/Imu, sensor_msgs/CompressedImage, the gnss_comm
// messages of the GVINS/ublox_driver stack and sensor_msgs/NavSatFix. Every message carries the
// original definition text and md5sum of its type, so python rosbag, rqt_bag and the original
// ROS nodes read these bags. This header stays free of ROS headers; the message types are in
// rosmsg/<package>/<Type>.h.
//
// Stamps. ROS stamps are nanoseconds since the Unix epoch in whatever clock the recording used;
// the caller decides that clock and passes `stamp_unix_ns` (must be > 0 and below 2^32 s).
// ros_stamp_from_utc() is the usual choice (M3DGR's LiDAR, IMU and camera stamps are system
// time synchronised to UTC); ublox_driver stamps NavSatFix and the iono parameters with GPS
// time counted from the Unix epoch (gnss_comm's time2sec), which ros_stamp_from_gpst() gives.
// The bag's record time of each message is its header stamp. gnss_comm's measurement and
// ephemeris messages have no header: their record time is an explicit argument, by default the
// message's own time (epoch, ttr) converted to UTC.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/gnss.hpp"
#include "core/imu.hpp"
#include "core/lidar.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/time.hpp"

namespace livgo::rosmsg {

enum class BagCompression { none, lz4 };

// t as Unix-epoch ns in UTC (Time::to_utc_ns).
std::int64_t ros_stamp_from_utc(Time t);
// t's GPS time counted from the Unix epoch without leap seconds (UTC + 18 s since 2017): the
// gtime_t convention ublox_driver uses for header stamps (ros::Time(time2sec(gpst))).
std::int64_t ros_stamp_from_gpst(Time t);

class BagWriter {
 public:
  // Creates (truncates) the bag. Throws InputError naming the file when it cannot be opened.
  explicit BagWriter(const std::string& path, BagCompression compression = BagCompression::none);
  ~BagWriter();  // closes the bag; errors while closing are swallowed (call close() to see them)
  BagWriter(BagWriter&&) noexcept;
  BagWriter& operator=(BagWriter&&) noexcept;
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  // A moved-from BagWriter may only be destroyed or assigned to.

  // Writes the index and closes the file. Further writes throw Error. Idempotent.
  void close();
  const std::string& path() const;
  std::uint64_t message_count() const;

  // sensor_msgs/Imu. angular_velocity = gyro (rad/s), linear_acceleration = accel *
  // accel_scale (1 keeps m/s^2; Livox's own /livox/imu carries g: pass 1/9.80665 to mimic it).
  // No orientation: orientation_covariance[0] = -1 as sensor_msgs/Imu prescribes.
  void write_imu(const std::string& topic, const ImuSample& imu, std::int64_t stamp_unix_ns,
                 const std::string& frame_id = "imu", double accel_scale = 1.0);

  // livox_ros_driver/CustomMsg (driver2: livox_ros_driver2/CustomMsg), as the Livox drivers
  // fill it: header.stamp = timebase = stamp_unix_ns (the scan start, point time_offset 0);
  // per point offset_time = time_offset in ns, reflectivity = intensity rounded to 0..255,
  // tag, line = ring (0..255); lidar_id 0.
  void write_livox(const std::string& topic, const LidarScan& scan, std::int64_t stamp_unix_ns,
                   bool driver2 = false, const std::string& frame_id = "livox_frame");

  // sensor_msgs/PointCloud2 in velodyne_pointcloud's XYZIRT layout: x y z intensity float32 at
  // 0 4 8 12, ring uint16 at 16, time float32 at 18 (seconds after header.stamp, which should
  // be the scan start), point_step 22, little endian, height 1, is_dense true.
  void write_pointcloud2(const std::string& topic, const LidarScan& scan,
                         std::int64_t stamp_unix_ns, const std::string& frame_id = "velodyne");

  // sensor_msgs/CompressedImage with the encoded bytes as given (format "jpeg" or "png", or
  // image_transport's "bgr8; jpeg compressed bgr8").
  void write_compressed_image(const std::string& topic, const std::vector<std::uint8_t>& data,
                              std::int64_t stamp_unix_ns, const std::string& format = "jpeg",
                              const std::string& frame_id = "camera");

  // gnss_comm/GnssMeasMsg as ublox_driver fills it from UBX-RXM-RAWX: one GnssObsMsg per
  // satellite (sat = gnss_comm_sat_no), in order of first appearance, time = the epoch as GPS
  // week + tow, one element per signal in every array, in the order given: freqs (Hz), CN0,
  // LLI (livgo's bits are RTKLIB's, as ublox_driver's), code (gnss_comm_code), psr/cp/dopp and
  // their standard deviations in m / cycles / Hz. A missing pseudorange or carrier phase is 0
  // with its status bit clear (ublox_driver's convention); a missing C/N0, Doppler or standard
  // deviation is 0 (gnss_comm has no flag for them). status = kGnssCommPsrValid |
  // kGnssCommCpValid | kGnssCommHalfCycleValid (phase present without the half-cycle LLI bit);
  // kGnssCommHalfCycleSubtracted is never set. Observations gnss_comm cannot number (QZSS,
  // SBAS, IRNSS, PRN out of range) are skipped; an epoch left empty is not written (as
  // ublox_driver does). Returns the number of observations written.
  std::size_t write_gnss_meas(const std::string& topic, const GnssEpoch& epoch,
                              std::optional<std::int64_t> record_unix_ns = std::nullopt);

  // gnss_comm/GnssEphemMsg (GPS, Galileo, BeiDou) as gnss_comm's ephem2msg and ublox_driver's
  // decoders fill it: ttr/toe/toc as GPS week + tow; week/toe_tow = toe in GPS time for every
  // system (BeiDou and Galileo converted, as ublox_driver does); ura in metres from the URA /
  // SISA index; tgd0/tgd1; A_dot = n_dot = 0. Returns false (nothing written) for a satellite
  // gnss_comm cannot number. Default record time: ttr in UTC.
  bool write_ephemeris(const std::string& topic, const rtk::KeplerEphemeris& eph,
                       std::optional<std::int64_t> record_unix_ns = std::nullopt);

  // gnss_comm/GnssGloEphemMsg: ttr = tof, toe (GPS week + tow), freqo = frequency channel,
  // iode (tb), health, age, ura in metres from the F_T index, PZ-90 state, tau_n (as broadcast,
  // RTKLIB's sign), gamma, delta_tau_n. Default record time: tof in UTC.
  bool write_glonass_ephemeris(const std::string& topic, const rtk::GlonassEphemeris& eph,
                               std::optional<std::int64_t> record_unix_ns = std::nullopt);

  // gnss_comm/StampedFloat64Array as ublox_driver publishes ionosphere parameters:
  // data = {alpha0..3, beta0..3}, header.stamp = stamp_unix_ns (ublox_driver: the ttr of the
  // subframe that carried them, GPS time from the Unix epoch), frame_id empty.
  void write_iono(const std::string& topic, const rtk::KlobucharParameters& klobuchar,
                  std::int64_t stamp_unix_ns);

  // sensor_msgs/NavSatFix: latitude/longitude in degrees, altitude = ellipsoidal height (m),
  // position covariance unknown. status/service default to STATUS_FIX / SERVICE_GPS
  // (ublox_driver itself writes the UBX fix type and carrier solution there).
  void write_navsatfix(const std::string& topic, double latitude_deg, double longitude_deg,
                       double height_m, std::int64_t stamp_unix_ns, std::int8_t status = 0,
                       std::uint16_t service = 1, const std::string& frame_id = "gnss");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- gnss_comm conventions (shared with the bag reader) -----------------------------------
// gnss_comm's satellite number (sat_no in gnss_utility.cpp): GPS 1-32 -> 1-32, GLONASS slot
// 1-27 -> 33-59, Galileo 1-38 -> 60-97, BeiDou 1-63 -> 98-160; 0 when gnss_comm has none
// (QZSS, SBAS, IRNSS, out of range).
std::uint32_t gnss_comm_sat_no(SatelliteId sat);
std::optional<SatelliteId> satellite_from_gnss_comm(std::uint32_t sat_no);

// gnss_comm's CODE_* number (RTKLIB's obs codes 1..48) for a RINEX 3 code ("1C", "2L", ...);
// 0 (CODE_NONE) when unknown. BeiDou B1I/B1Q ("2I"/"2Q", and "1I"/"1Q") map to CODE_L1I/L1Q
// (47/48), as ublox_driver's ubx_sig does. The inverse returns nullopt for 0 or unknown numbers
// and maps BeiDou 40/41/47/48 back to "2I"/"2Q".
std::uint8_t gnss_comm_code(GnssSystem system, std::array<char, 2> rinex_code);
std::optional<std::array<char, 2>> rinex_code_from_gnss_comm(GnssSystem system, std::uint8_t code);

// Tracking status bits of GnssObsMsg.status (UBX-RXM-RAWX trkStat & 0x0F).
constexpr std::uint8_t kGnssCommPsrValid = 0x01;
constexpr std::uint8_t kGnssCommCpValid = 0x02;
constexpr std::uint8_t kGnssCommHalfCycleValid = 0x04;
constexpr std::uint8_t kGnssCommHalfCycleSubtracted = 0x08;

// URA in metres as ublox_driver stores it in the ephemeris messages, from the broadcast index:
// GPS/BeiDou URA index (2^(i/2+1) below 6, else 2^(i-2)), Galileo SISA index, GLONASS F_T.
// Negative for "no accuracy prediction". The inverse picks the index whose value is nearest.
double gnss_comm_ura_m(GnssSystem system, int ura_index);
int ura_index_from_gnss_comm(GnssSystem system, double ura_m);

}  // namespace livgo::rosmsg
