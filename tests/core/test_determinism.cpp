// Determinism (engine/core/forces.cpp's per-pair slots and fixed-order gather, hash.cpp): a
// small random packing of spheres and two-sphere clumps settling under gravity with JKR and
// friction gives the same state_hash with 1 and 2 OpenMP threads (really split: the parallel
// threshold is set to 0) and in two runs, and the same layouts of the wall- and pair-slot pools.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>

#include "engine/core/hash.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

struct Packing {
  uint64_t hash;
  size_t touching;  // sphere-sphere contact-steps over the run
  size_t wall_owners;  // sphere-steps with a wall-slot block over the run
  std::vector<uint32_t> wall_block, wall_key, wall_free;  // the pool's layout at the end
  std::vector<uint32_t> pair_slot, pair_free;             // the pair-slot pool's, too
  size_t pair_handouts;  // steps on which the pair pool was not the previous step's (grew or reused)
};

Packing settle(int threads, int steps) {
  omp_set_num_threads(threads);
  test::PackingSpec spec;
  spec.seed = 7;
  spec.spacing = 26e-6;
  spec.layers = 4;
  spec.parallel_min_spheres = 0;  // below the default (2048) a step runs on one thread anyway
  spec.shapes = {{{{0, 0, 0}, 10e-6}}, {{{0, 0, 0}, 7e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
  const std::unique_ptr<World> packing = test::small_packing(spec);
  World& w = *packing;
  size_t touching = 0, owners = 0, handouts = 0;
  std::vector<uint32_t> last_of;
  for (int k = 0; k < steps; ++k) {
    w.step();
    for (uint8_t t : w.state().nb.touching) touching += t;
    for (uint32_t b : w.state().walls.block) owners += b != 0;
    handouts += w.state().nb.slots.of != last_of;
    last_of = w.state().nb.slots.of;
  }
  omp_set_num_threads(1);
  const State& s = w.state();
  EXPECT_STREQ(s.nb.slots.check(), "");
  return {state_hash(s), touching, owners, s.walls.block, s.walls.key, s.walls.free_blocks,
          s.nb.slots.of, s.nb.slots.free, handouts};
}

TEST(Determinism, SettlingJkrPackingHasTheSameStateHashFor1And2ThreadsAndTwoRuns) {
  const int steps = 2000;
  const Packing one = settle(1, steps);
  const Packing two = settle(2, steps);
  const Packing again = settle(1, steps);
  std::printf("determinism: hash 1 thread %s, 2 threads %s, rerun %s; %zu contacts, %zu wall-slot owners (sphere-steps)\n",
              hash_hex(one.hash).c_str(), hash_hex(two.hash).c_str(), hash_hex(again.hash).c_str(),
              one.touching, one.wall_owners);
  EXPECT_GT(one.touching, 5000u);  // the packing is in contact (the check means something)
  EXPECT_EQ(one.hash, two.hash);
  EXPECT_EQ(one.hash, again.hash);
  // the wall-slot pool is handed out in sphere order, so its layout does not depend on the
  // threads either (a checkpoint written with 2 threads is the one written with 1)
  EXPECT_GT(one.wall_owners, 100u);  // spheres hit the floor and side walls: blocks come and go
  EXPECT_EQ(one.wall_owners, two.wall_owners);
  EXPECT_EQ(one.wall_block, two.wall_block);
  EXPECT_EQ(one.wall_key, two.wall_key);
  EXPECT_EQ(one.wall_free, two.wall_free);
  // and so is the pair slots' (pair_slots.h): contacts begin and end all the time
  EXPECT_GT(one.pair_handouts, 100u);
  EXPECT_EQ(one.pair_slot, two.pair_slot);
  EXPECT_EQ(one.pair_free, two.pair_free);
}

TEST(Determinism, HashHexIs16LowercaseDigits) {
  EXPECT_EQ(hash_hex(0xABCDEFull), "0000000000abcdef");
}

}  // namespace
