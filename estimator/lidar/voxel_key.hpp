#pragma once
// Integer voxel coordinates and their hash, shared by the voxel map and the scan downsample.
#include <cstddef>
#include <cstdint>

namespace livgo::lidar {

// splitmix64's finaliser: a cheap, well-mixed 64-bit hash (also the downsample's
// deterministic "random" draw).
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// floor(p / voxel_size), per axis.
struct VoxelKey {
  long long x = 0;
  long long y = 0;
  long long z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct VoxelKeyHash {
  // Unsigned arithmetic (signed overflow is undefined). The classic XOR of three products
  // collides often for the small, dense keys of a local map; a multiply-add chain through
  // splitmix64 spreads them.
  std::size_t operator()(const VoxelKey& k) const noexcept {
    const auto u = [](long long v) { return static_cast<std::uint64_t>(v); };
    const std::uint64_t h = (u(k.x) * 0x9e3779b97f4a7c15ULL + u(k.y)) * 0x9e3779b97f4a7c15ULL + u(k.z);
    return static_cast<std::size_t>(splitmix64(h));
  }
};

}  // namespace livgo::lidar
