#include "ingest/sensor_message.hpp"

namespace livgo::ingest {

namespace {

struct KindName {
  const char* operator()(const ImuSample&) const { return "imu"; }
  const char* operator()(const LidarScan&) const { return "lidar"; }
  const char* operator()(const Image&) const { return "image"; }
  const char* operator()(const GnssEpoch&) const { return "gnss_epoch"; }
  const char* operator()(const rtk::KeplerEphemeris&) const { return "ephemeris"; }
  const char* operator()(const rtk::GlonassEphemeris&) const { return "glonass_ephemeris"; }
  const char* operator()(const IonoParameters&) const { return "iono"; }
  const char* operator()(const NavSatFix&) const { return "fix"; }
};

}  // namespace

const char* kind_name(const SensorData& data) { return std::visit(KindName{}, data); }

}  // namespace livgo::ingest
