#pragma once
// One item of the ingest stream: a core sensor type, when it happened (GPS time) and where it
// came from. The variant keeps the stream free of ROS and RTKLIB types.
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "core/gnss.hpp"
#include "core/image.hpp"
#include "core/imu.hpp"
#include "core/lidar.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/time.hpp"

namespace livgo::ingest {

// GPS broadcast ionosphere parameters as received (gnss_comm iono_params, RINEX nav header).
struct IonoParameters {
  Time t;
  rtk::KlobucharParameters klobuchar;
};

// The receiver's own position solution (sensor_msgs/NavSatFix).
struct NavSatFix {
  Time t;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;  // ellipsoidal
  int status = 0;         // sensor_msgs/NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  int service = 0;
};

using SensorData = std::variant<ImuSample, LidarScan, Image, GnssEpoch, rtk::KeplerEphemeris,
                                rtk::GlonassEphemeris, IonoParameters, NavSatFix>;

struct SensorMessage {
  // The ordering key of the stream, GPS time: the sample time for IMU/images/fixes, the scan
  // start for LiDAR, the epoch for GNSS observations, the time it was received (bag record
  // time, RINEX transmission time) for ephemerides and ionosphere parameters.
  Time t;
  std::string topic;       // bag topic, or the file name for RINEX/UBX
  std::size_t source = 0;  // index of the source in the MergedStream (0 for a lone source)
  SensorData data;
};

// "imu", "lidar", "image", "gnss_epoch", "ephemeris", "glonass_ephemeris", "iono", "fix".
const char* kind_name(const SensorData& data);

}  // namespace livgo::ingest
