// The flat open-addressing tables of the LiDAR hot paths against std::unordered_map /
// std::unordered_set under random inserts, lookups and removals (growth, probe chains across
// the array's end, rebuilds into the spare array).
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "estimator/lidar/voxel_table.hpp"
#include "pipeline/flat_key_set.hpp"

namespace livgo {
namespace {

struct Payload {
  int value = 0;
};

TEST(VoxelTable, BehavesLikeAnUnorderedMap) {
  lidar::VoxelTable<Payload> table;
  std::unordered_map<lidar::VoxelKey, int, lidar::VoxelKeyHash> reference;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coordinate(-40, 40);
  const auto random_key = [&] {
    return lidar::VoxelKey{coordinate(rng), coordinate(rng), coordinate(rng) / 8};
  };
  for (int round = 0; round < 20; ++round) {
    for (int i = 0; i < 3000; ++i) {
      const lidar::VoxelKey key = random_key();
      std::unique_ptr<Payload>& slot = table.at(key);
      if (!slot) slot = std::make_unique<Payload>(Payload{round * 100000 + i});
      reference.try_emplace(key, slot->value);
    }
    ASSERT_EQ(table.size(), reference.size());
    for (int i = 0; i < 3000; ++i) {
      const lidar::VoxelKey key = random_key();
      const Payload* found = table.find(key);
      const auto expected = reference.find(key);
      ASSERT_EQ(found != nullptr, expected != reference.end());
      if (found) {
        EXPECT_EQ(found->value, expected->second);
      }
    }
    // Drop a slab, as the sliding map drops what is far away.
    const int x0 = coordinate(rng);
    const auto far = [&](const lidar::VoxelKey& k) { return k.x > x0 && k.x < x0 + 15; };
    std::size_t expected_dropped = 0;
    for (auto it = reference.begin(); it != reference.end();) {
      if (far(it->first)) {
        it = reference.erase(it);
        ++expected_dropped;
      } else {
        ++it;
      }
    }
    EXPECT_EQ(table.erase_if([&](const lidar::VoxelKey& k, const Payload&) { return far(k); }),
              expected_dropped);
    ASSERT_EQ(table.size(), reference.size());
    std::size_t visited = 0;
    table.for_each([&](const lidar::VoxelKey& k, const Payload& p) {
      ++visited;
      ASSERT_TRUE(reference.count(k));
      EXPECT_EQ(reference.at(k), p.value);
    });
    EXPECT_EQ(visited, reference.size());
    for (const auto& [key, value] : reference) ASSERT_NE(table.find(key), nullptr);
  }
}

TEST(FlatKeySet, BehavesLikeAnUnorderedSet) {
  pipeline::FlatKeySet set;
  std::unordered_set<std::uint64_t> reference;
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200000; ++i) {
    // Dense packed keys like the accumulator's, and the extremes of the 63-bit range.
    const std::uint64_t key = i % 1000 == 0 ? (rng() >> 1) : (rng() % 50000) << 21;
    EXPECT_EQ(set.insert(key), reference.insert(key).second) << key;
  }
  EXPECT_EQ(set.size(), reference.size());
  EXPECT_EQ(set.insert(0), reference.insert(0).second);
  EXPECT_FALSE(set.insert(0));
  const std::uint64_t largest = (std::uint64_t{1} << 63) - 1;
  EXPECT_EQ(set.insert(largest), reference.insert(largest).second);
  EXPECT_FALSE(set.insert(largest));
  EXPECT_EQ(set.size(), reference.size());
}

}  // namespace
}  // namespace livgo
