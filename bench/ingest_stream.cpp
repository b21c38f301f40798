// Whole-bag streaming throughput: reads and decodes every configured message of a ROS1 bag
// (LiDAR scans, IMU, JPEG images decoded to pixels, GNSS) through ingest's RosbagSource, and
// prints one JSON line. `make bench` runs it under GNU time for the peak RSS.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <variant>

#include "core/error.hpp"
#include "core/rig.hpp"
#include "ingest/rosbag_source.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: livgo_bench_ingest_stream BAG\n");
    return 2;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    livgo::ingest::RosbagSource source(argv[1],
                                       livgo::ingest::RosbagSourceOptions::from_rig({}));
    std::size_t messages = 0, points = 0, pixels = 0;
    while (auto message = source.next()) {
      ++messages;
      if (const auto* scan = std::get_if<livgo::LidarScan>(&message->data)) points += scan->points.size();
      if (const auto* image = std::get_if<livgo::Image>(&message->data)) pixels += image->pixels.size();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double bytes = static_cast<double>(std::filesystem::file_size(argv[1]));
    std::printf("{\"name\": \"ingest_stream\", \"bag_mb\": %.1f, \"wall_s\": %.2f, "
                "\"mb_per_s\": %.1f, \"messages\": %zu, \"points\": %zu, \"image_bytes\": %zu}\n",
                bytes / 1e6, seconds, bytes / 1e6 / seconds, messages, points, pixels);
    return 0;
  } catch (const livgo::Error& e) {
    std::fprintf(stderr, "livgo_bench_ingest_stream: %s\n", e.what());
    return 1;
  }
}
