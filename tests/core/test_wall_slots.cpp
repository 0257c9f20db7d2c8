// The wall-slot pool (engine/core/wall_slots.cpp): blocks handed out and taken back in sphere
// order whatever order the requests came in, freed blocks reused, the dense (per-sphere) view
// and back, and the consistency check that guards state files.
#include <gtest/gtest.h>

#include "engine/core/wall_slots.h"

using namespace spreadlab;

namespace {

WallSlotSet slots_with(uint32_t key, double t) {
  WallSlotSet s;
  s.key[1] = key;
  s.hist[1].tangential = {t, 0, 0};
  s.roll[1] = {0, t, 0};
  return s;
}

TEST(WallSlots, BlocksAreHandedOutInSphereOrderWhateverTheRequestOrder) {
  auto make = [](std::vector<uint32_t> order) {
    WallSlots w;
    w.block.assign(10, 0);
    w.rolling = true;
    for (uint32_t i : order) w.pending_new.push_back({i, slots_with(100 + i, i)});
    w.apply_pending();
    return w;
  };
  const WallSlots a = make({7, 2, 5}), b = make({2, 5, 7});
  EXPECT_EQ(a.block, b.block);
  EXPECT_EQ(a.key, b.key);
  EXPECT_EQ(a.block[2], 1u);  // sphere 2 first: block 0
  EXPECT_EQ(a.block[5], 2u);
  EXPECT_EQ(a.block[7], 3u);
  EXPECT_EQ(a.key_of(7, 1), 107u);
  EXPECT_EQ(a.key_of(7, 0), 0u);
  EXPECT_EQ(a.key_of(3, 1), 0u);  // no block: every slot free
  EXPECT_EQ(a.hist[2 * kWallSlots + 1].tangential.x, 7.0);
  EXPECT_EQ(a.roll[2 * kWallSlots + 1].y, 7.0);
  EXPECT_EQ(a.slots_in_use(), 3u);
  EXPECT_TRUE(a.pending_new.empty());
  EXPECT_STREQ(a.check(10), "");
}

TEST(WallSlots, ReleasedBlocksAreReusedBeforeThePoolGrows) {
  WallSlots w;
  w.block.assign(6, 0);
  for (uint32_t i : {0u, 1u, 2u}) w.pending_new.push_back({i, slots_with(1, 0)});
  w.apply_pending();
  ASSERT_EQ(w.n_blocks(), 3u);
  // sphere 1 lets go (its slots were cleared by the force stage), sphere 4 arrives
  w.key[(w.block[1] - 1) * kWallSlots + 1] = 0;
  w.pending_release.push_back(1);
  w.pending_new.push_back({4, slots_with(9, 0)});
  w.apply_pending();
  EXPECT_EQ(w.n_blocks(), 3u);  // no growth
  EXPECT_EQ(w.block[1], 0u);
  EXPECT_EQ(w.block[4], 2u);  // sphere 1's block
  EXPECT_EQ(w.key_of(4, 1), 9u);
  EXPECT_STREQ(w.check(6), "");
}

TEST(WallSlots, DenseViewRoundTrips) {
  const size_t n = 5;
  std::vector<uint32_t> keys(n * kWallSlots, 0);
  std::vector<contact::History> hists(n * kWallSlots);
  std::vector<Vec3> rolls(n * kWallSlots);
  keys[3 * kWallSlots + 2] = 42;
  hists[3 * kWallSlots + 2].tangential = {1e-9, 2e-9, 0};
  hists[3 * kWallSlots + 2].bonded = 1;
  rolls[3 * kWallSlots + 2] = {0, 0, 3e-12};
  const WallSlots w = WallSlots::from_dense(n, keys, hists, rolls);
  EXPECT_EQ(w.n_blocks(), 1u);  // one sphere at a wall, one block
  std::vector<uint32_t> k2;
  std::vector<contact::History> h2;
  std::vector<Vec3> r2;
  w.to_dense(k2, h2, r2);
  EXPECT_EQ(k2, keys);
  EXPECT_EQ(h2[3 * kWallSlots + 2].tangential.y, 2e-9);
  EXPECT_EQ(h2[3 * kWallSlots + 2].bonded, 1u);
  EXPECT_EQ(r2[3 * kWallSlots + 2].z, 3e-12);
  // without rolling springs the dense view has none
  const WallSlots plain = WallSlots::from_dense(n, keys, hists, {});
  plain.to_dense(k2, h2, r2);
  EXPECT_TRUE(r2.empty());
  EXPECT_TRUE(plain.roll.empty());
}

TEST(WallSlots, CheckNamesInconsistentArrays) {
  WallSlots w;
  w.block.assign(4, 0);
  w.pending_new.push_back({0, slots_with(1, 0)});
  w.apply_pending();
  EXPECT_STREQ(w.check(4), "");
  EXPECT_STRNE(w.check(5), "");  // one block index per sphere
  WallSlots twice = w;
  twice.block[3] = 1;  // two spheres on one block
  EXPECT_NE(std::string(twice.check(4)).find("owned twice"), std::string::npos);
  WallSlots out = w;
  out.block[2] = 7;
  EXPECT_STRNE(out.check(4), "");
  WallSlots freed = w;
  freed.free_blocks.push_back(0);  // owned and free
  EXPECT_STRNE(freed.check(4), "");
  WallSlots ragged = w;
  ragged.hist.pop_back();
  EXPECT_STRNE(ragged.check(4), "");
}

}  // namespace
