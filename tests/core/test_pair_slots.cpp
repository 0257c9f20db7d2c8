// The pair-slot pool (engine/core/pair_slots.cpp): slots handed out in entry order whatever
// order the requests came in, freed slots reused before the pool grows, renumbering in entry
// order at a rebuild, the per-entry view of older state files, and the consistency check that
// guards state files. (Its use by the force stage: test_determinism.cpp, test_state_io.cpp,
// test_spatial_order.cpp, and every physics test that steps a World.)
#include <gtest/gtest.h>

#include "engine/core/pair_slots.h"

using namespace spreadlab;

namespace {

PairSlots::New contact_at(uint32_t entry, double t) {
  PairSlots::New n{entry, {}, {t, 2 * t, 0}, {0, 0, 3 * t}};
  n.h.tangential = {t, 0, 0};
  return n;
}

TEST(PairSlots, SlotsAreHandedOutInEntryOrderWhateverTheRequestOrder) {
  auto make = [](std::vector<uint32_t> order) {
    PairSlots p;
    p.of.assign(10, 0u);
    for (uint32_t k : order) p.pending_new.push_back(contact_at(k, k));
    p.apply_pending();
    return p;
  };
  const PairSlots a = make({7, 2, 5}), b = make({2, 5, 7});
  EXPECT_EQ(a.of, b.of);
  EXPECT_EQ(a.of[2], 1u);  // entry 2 first: slot 0
  EXPECT_EQ(a.of[5], 2u);
  EXPECT_EQ(a.of[7], 3u);
  EXPECT_EQ(a.history(7).tangential.x, 7.0);
  EXPECT_EQ(a.f[2].y, 14.0);
  EXPECT_EQ(a.tj[2].z, 21.0);  // the torque on j travels with its force
  EXPECT_EQ(a.history(3).tangential.x, 0.0);  // no slot: a clear history
  EXPECT_TRUE(a.pending_new.empty());
  EXPECT_STREQ(a.check(), "");
}

TEST(PairSlots, ReleasedSlotsAreReusedBeforeThePoolGrowsAndTheLayoutIgnoresTheOrderOfReleases) {
  auto make = [](std::vector<uint32_t> releases) {
    PairSlots p;
    p.of.assign(8, 0u);
    for (uint32_t k : {0u, 1u, 2u, 3u}) p.pending_new.push_back(contact_at(k, 1));
    p.apply_pending();
    // entries 1 and 3 let go (the force stage clears their slot index), 6 and 5 arrive
    for (uint32_t k : releases) {
      p.pending_release.push_back(p.of[k]);
      p.of[k] = 0;
    }
    p.pending_new.push_back(contact_at(6, 6));
    p.pending_new.push_back(contact_at(5, 5));
    p.apply_pending();
    return p;
  };
  const PairSlots a = make({1, 3}), b = make({3, 1});
  EXPECT_EQ(a.of, b.of);
  EXPECT_EQ(a.free, b.free);
  EXPECT_EQ(a.n_slots(), 4u);  // no growth
  EXPECT_TRUE(a.free.empty());
  EXPECT_EQ(a.of[1], 0u);
  EXPECT_EQ(a.of[3], 0u);
  // freed slots 1 and 3 (0-based) are stacked in order: entry 5 gets slot 3, entry 6 slot 1
  EXPECT_EQ(a.of[5], 4u);
  EXPECT_EQ(a.of[6], 2u);
  EXPECT_EQ(a.history(6).tangential.x, 6.0);
  EXPECT_EQ(a.history(5).tangential.x, 5.0);
  EXPECT_STREQ(a.check(), "");
}

TEST(PairSlots, CompactRenumbersInEntryOrderAndKeepsEachEntrysContents) {
  PairSlots p;
  p.of.assign(6, 0u);
  for (uint32_t k : {4u, 1u, 5u}) p.pending_new.push_back(contact_at(k, k));
  p.apply_pending();
  p.pending_release.push_back(p.of[1]);
  p.of[1] = 0;
  p.apply_pending();
  ASSERT_EQ(p.free.size(), 1u);
  p.compact();
  EXPECT_EQ(p.n_slots(), 2u);
  EXPECT_TRUE(p.free.empty());
  EXPECT_EQ(p.of[4], 1u);
  EXPECT_EQ(p.of[5], 2u);
  EXPECT_EQ(p.history(4).tangential.x, 4.0);
  EXPECT_EQ(p.f[p.of[5] - 1].y, 10.0);
  EXPECT_EQ(p.tj[p.of[5] - 1].z, 15.0);
  EXPECT_GE(p.hist.capacity(), 2u + 64u);  // room to grow by steps, not by doubling
  EXPECT_STREQ(p.check(), "");
}

TEST(PairSlots, FromDenseGivesASlotToEveryTouchingOrBondedEntry) {
  std::vector<contact::History> h(5);
  std::vector<Vec3> f(5);
  std::vector<uint8_t> touching = {0, 1, 0, 1, 0};
  h[1].tangential = {1, 0, 0};
  f[1] = {0, 0, 1};
  h[2].bonded = 1;  // a bond that holds at negative overlap: no force, but a history
  h[3].aux = 0.5f;
  const PairSlots p = PairSlots::from_dense(h, f, touching);
  EXPECT_EQ(p.n_slots(), 3u);
  EXPECT_EQ(p.of, (std::vector<uint32_t>{0, 1, 2, 3, 0}));
  EXPECT_EQ(p.history(1).tangential.x, 1.0);
  EXPECT_EQ(p.f[0].z, 1.0);
  EXPECT_EQ(p.tj.size(), p.n_slots());  // scratch of the force stage, not in old files
  EXPECT_EQ(p.history(2).bonded, 1u);
  EXPECT_EQ(p.history(3).aux, 0.5f);
  EXPECT_STREQ(p.check(), "");
}

TEST(PairSlots, CheckFindsSlotsOutOfRangeOwnedTwiceOrLost) {
  PairSlots p;
  p.of = {1, 2, 0};
  p.hist.resize(2);
  p.f.resize(2);
  p.tj.resize(2);
  EXPECT_STREQ(p.check(), "");
  p.of[2] = 3;
  EXPECT_NE(std::string(p.check()), "");  // out of range
  p.of[2] = 1;
  EXPECT_NE(std::string(p.check()), "");  // owned twice
  p.of[2] = 0;
  p.free = {1};
  EXPECT_NE(std::string(p.check()), "");  // free and owned
  p.free.clear();
  p.of[1] = 0;
  EXPECT_NE(std::string(p.check()), "");  // slot 1 neither owned nor free
  p.free = {1};
  EXPECT_STREQ(p.check(), "");
  p.f.resize(3);
  EXPECT_NE(std::string(p.check()), "");  // unequal arrays
  p.f.resize(2);
  p.tj.resize(1);
  EXPECT_NE(std::string(p.check()), "");
}

}  // namespace
