#pragma once
// A set of 63-bit keys in one flat array (open addressing, linear probing): the map
// accumulator inserts every undistorted point of every frame (24,000 per frame into millions of
// keys), and std::unordered_set's node per key and division per lookup made it the pipeline's
// largest cost, on the cores the estimator's association threads need.
#include <cstdint>
#include <vector>

#include "estimator/lidar/voxel_key.hpp"

namespace livgo::pipeline {

class FlatKeySet {
 public:
  // True when the key was not there yet. Keys must be below 2^63 (the top bit marks empty).
  bool insert(std::uint64_t key) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    for (std::size_t i = slot_of(key);; i = (i + 1) & mask_) {
      if (slots_[i] == key) return false;
      if (slots_[i] == kEmpty) {
        slots_[i] = key;
        ++size_;
        return true;
      }
    }
  }
  std::size_t size() const { return size_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  // Mixed: packed voxel keys differ in few, high bits.
  std::size_t slot_of(std::uint64_t key) const {
    return static_cast<std::size_t>(lidar::splitmix64(key)) & mask_;
  }
  void grow() {
    std::vector<std::uint64_t> old = std::move(slots_);
    slots_.assign(old.empty() ? 1024 : 2 * old.size(), kEmpty);
    mask_ = slots_.size() - 1;
    size_ = 0;
    for (const std::uint64_t key : old) {
      if (key != kEmpty) insert(key);
    }
  }

  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace livgo::pipeline
