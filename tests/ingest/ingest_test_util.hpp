#pragma once
// Helpers shared by the ingest tests: fresh folders, reading a whole source, sample data.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/rig.hpp"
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

}  // namespace livgo::ingest::test
