#pragma once
// The voxel map's root voxels by key, in one flat array (open addressing, linear probing,
// power-of-two capacity, at most half full). Every LiDAR point looks up its root (and up to
// three neighbours) in every association and once more when it is inserted: with
// std::unordered_map each lookup was a division, a bucket and a node in three places in
// memory, the update's largest cost. Removal (the sliding map, every few seconds) rebuilds the
// array from the survivors into a kept spare array.
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "estimator/lidar/voxel_key.hpp"

namespace livgo::lidar {

template <class Node>
class VoxelTable {
 public:
  Node* find(const VoxelKey& key) const {
    if (size_ == 0) return nullptr;
    for (std::size_t i = slot_of(key);; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (!s.node) return nullptr;
      if (s.key == key) return s.node.get();
    }
  }

  // The slot of `key`, created empty (null) when absent; the caller fills it at once.
  std::unique_ptr<Node>& at(const VoxelKey& key) {
    if (2 * (size_ + 1) > slots_.size()) rebuild(slots_.empty() ? 1024 : 2 * slots_.size());
    for (std::size_t i = slot_of(key);; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (!s.node) {
        s.key = key;
        ++size_;
        return s.node;
      }
      if (s.key == key) return s.node;
    }
  }

  // Removes every root for which drop(key, node) is true; returns how many.
  template <class Drop>
  std::size_t erase_if(Drop drop) {
    std::size_t dropped = 0;
    for (Slot& s : slots_) {
      if (s.node && drop(s.key, *s.node)) {
        s.node.reset();
        ++dropped;
      }
    }
    if (dropped > 0) {
      size_ -= dropped;
      rebuild(slots_.size());  // probe chains must not have holes
    }
    return dropped;
  }

  template <class Visit>
  void for_each(Visit visit) const {
    for (const Slot& s : slots_) {
      if (s.node) visit(s.key, *s.node);
    }
  }

  std::size_t size() const { return size_; }

 private:
  struct Slot {
    VoxelKey key;
    std::unique_ptr<Node> node;  // null: empty
  };

  std::size_t slot_of(const VoxelKey& key) const { return VoxelKeyHash{}(key) & mask_; }

  // The old array becomes the spare for the next rebuild of the same size: the sliding map
  // rebuilds every few seconds, and a fresh multi-megabyte allocation each time (mmap, page
  // faults, glibc raising its mmap threshold) slowed the rest of the frame.
  void rebuild(std::size_t capacity) {
    std::vector<Slot> old =
        spare_.size() == capacity ? std::move(spare_) : std::vector<Slot>(capacity);
    old.swap(slots_);  // slots_: all empty (moved-from slots hold null nodes)
    mask_ = capacity - 1;
    for (Slot& s : old) {
      if (!s.node) continue;
      std::size_t i = slot_of(s.key);
      while (slots_[i].node) i = (i + 1) & mask_;
      slots_[i] = std::move(s);
    }
    spare_ = std::move(old);
  }

  std::vector<Slot> slots_;
  std::vector<Slot> spare_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace livgo::lidar
