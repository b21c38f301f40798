#pragma once
// Helpers shared by the ingest tests: fresh folders, reading a whole source, sample data.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "ingest/rosbag_source.hpp"
#include "ingest/source.hpp"

namespace livgo::ingest::test {

inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("livgo_ingest_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::vector<SensorMessage> read_all(Source& source) {
  std::vector<SensorMessage> out;
  while (auto m = source.next()) out.push_back(std::move(*m));
  return out;
}

template <class T>
std::vector<T> all_of(const std::vector<SensorMessage>& messages) {
  std::vector<T> out;
  for (const auto& m : messages) {
    if (const T* v = std::get_if<T>(&m.data)) out.push_back(*v);
  }
  return out;
}

inline RosbagSourceOptions options_for(const RigTopics& topics, double bag_to_gps_s = 18.0) {
  RosbagSourceOptions o;
  o.topics = topics;
  o.time.bag_to_gps_s = bag_to_gps_s;
  return o;
}

// `epochs` epochs one second apart of G05 and E11 on L1/E1: pseudorange 21234567.125 m + k,
// phase 111589123.5 cycles + k (epoch k), for RINEX files written in the tests.
inline rtk::ObservationFile small_obs_file(int epochs = 4) {
  rtk::ObservationFile file;
  file.station.marker_name = "TEST";
  for (int k = 0; k < epochs; ++k) {
    GnssEpoch epoch;
    epoch.t = Time::from_gpst_calendar(2024, 6, 24, 8, 20, 18.0 + k);
    for (const SatelliteId sat :
         {SatelliteId{GnssSystem::gps, 5}, SatelliteId{GnssSystem::galileo, 11}}) {
      GnssObservation o;
      o.sat = sat;
      o.code = {{'1', 'C'}};
      o.frequency_hz = 1575.42e6;
      o.pseudorange_m = 21234567.125 + k;
      o.carrier_phase_cycles = 111589123.5 + k;
      o.doppler_hz = -100.0;
      o.cn0_dbhz = 45.0;
      epoch.observations.push_back(o);
    }
    file.epochs.push_back(epoch);
  }
  return file;
}

// UBX frames built byte by byte (little endian, like x86).
using Bytes = std::vector<std::uint8_t>;

template <class T>
void put(Bytes& b, std::size_t at, T value) {
  std::memcpy(b.data() + at, &value, sizeof value);
}

// Sync chars, class, id, length, payload, Fletcher checksum over class..payload.
inline Bytes ubx_frame(std::uint8_t cls, std::uint8_t id, const Bytes& payload) {
  Bytes out = {0xB5,
               0x62,
               cls,
               id,
               static_cast<std::uint8_t>(payload.size() & 0xFF),
               static_cast<std::uint8_t>(payload.size() >> 8)};
  out.insert(out.end(), payload.begin(), payload.end());
  std::uint8_t a = 0, b = 0;
  for (std::size_t i = 2; i < out.size(); ++i) {
    a = static_cast<std::uint8_t>(a + out[i]);
    b = static_cast<std::uint8_t>(b + a);
  }
  out.push_back(a);
  out.push_back(b);
  return out;
}

}  // namespace livgo::ingest::test
