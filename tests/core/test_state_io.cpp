// State files (engine/core/state_io.cpp): a round trip is bit-identical, every array included,
// and files of versions 2 (wall slots as one array of {key, history}), 3 (every sphere's
// slots in three arrays) and 6 (one history and force per list entry), as the bed caches and
// checkpoints of earlier versions hold them, read into the same state, which steps on exactly
// as the original.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/core/hash.h"
#include "engine/core/state_io.h"
#include "engine/util/errors.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

std::unique_ptr<World> stepped_packing() {
  test::PackingSpec spec;
  spec.seed = 5;
  spec.layers = 2;
  spec.rolling = true;  // rolling springs too (stored apart since version 3)
  spec.shapes = {{{{0, 0, 0}, 10e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
  auto w = test::small_packing(spec);
  // the packing rattles: step until spheres touch the floor (wall slots in use, deterministic)
  auto used = [&] { return w->state().walls.slots_in_use(); };
  w->run(1000);
  for (int k = 0; k < 100 && used() < 2; ++k) w->run(50);
  return w;
}

template <class T>
void put_vec(std::string& out, const std::vector<T>& v) {
  const uint64_t n = v.size();
  put_bytes(out, &n, sizeof n);
  put_bytes(out, v.data(), n * sizeof(T));
}

// Every list entry's history (versions before 7 stored one per entry).
std::vector<contact::History> dense_histories(const NeighbourList& nb) {
  std::vector<contact::History> h(nb.size());
  for (size_t k = 0; k < h.size(); ++k) h[k] = nb.history(k);
  return h;
}

// The layout of version 2, 3 or 6, written field by field as those versions did.
std::string old_version(const State& s, uint32_t version) {
  std::string out;
  const uint64_t nc = s.n_clumps(), ns = s.n_spheres();
  const uint8_t valid = s.nb.valid;
  put_bytes(out, "SPLSTATE", 8);
  put_bytes(out, &version, sizeof version);
  put_bytes(out, &nc, sizeof nc);
  put_bytes(out, &ns, sizeof ns);
  put_bytes(out, &s.time, sizeof s.time);
  put_bytes(out, &s.step, sizeof s.step);
  put_bytes(out, &s.blade, sizeof s.blade);
  put_bytes(out, &s.nb.builds, sizeof s.nb.builds);
  put_bytes(out, &valid, sizeof valid);
  put_vec(out, s.clump_type); put_vec(out, s.clump_first_sphere); put_vec(out, s.pos); put_vec(out, s.quat);
  put_vec(out, s.vel); put_vec(out, s.angmom); put_vec(out, s.omega); put_vec(out, s.force); put_vec(out, s.torque);
  put_vec(out, s.sphere_clump); put_vec(out, s.sphere_radius); put_vec(out, s.sphere_pos); put_vec(out, s.sphere_offset);
  put_vec(out, s.sphere_force); put_vec(out, s.sphere_torque);
  struct HistoryV2 {
    Vec3 tangential, rolling;
    uint32_t bonded;
    float aux;
  };
  struct Slot {
    uint32_t key;
    HistoryV2 hist;
  };
  static_assert(sizeof(HistoryV2) == 56 && sizeof(Slot) == 64);
  auto v2 = [](const contact::History& h, const std::vector<Vec3>& roll, size_t k) {
    return HistoryV2{h.tangential, roll.empty() ? Vec3{} : roll[k], h.bonded, h.aux};
  };
  std::vector<uint32_t> keys;
  std::vector<contact::History> hists;
  std::vector<Vec3> rolls;
  s.walls.to_dense(keys, hists, rolls);
  if (version >= 4) {
    put_vec(out, s.walls.block); put_vec(out, s.walls.key); put_vec(out, s.walls.hist); put_vec(out, s.walls.roll);
    put_vec(out, s.walls.free_blocks);
  } else if (version == 2) {
    std::vector<Slot> slots(keys.size());
    for (size_t k = 0; k < slots.size(); ++k) slots[k] = {keys[k], v2(hists[k], rolls, k)};
    put_vec(out, slots);
  } else {
    put_vec(out, keys); put_vec(out, hists); put_vec(out, rolls);
  }
  put_vec(out, s.nb.start); put_vec(out, s.nb.j);
  const std::vector<contact::History> nb_hist = dense_histories(s.nb);
  if (version == 2) {
    std::vector<HistoryV2> hist(nb_hist.size());
    for (size_t k = 0; k < hist.size(); ++k) hist[k] = v2(nb_hist[k], s.nb.roll, k);
    put_vec(out, hist);
  } else {
    put_vec(out, nb_hist); put_vec(out, s.nb.roll);
  }
  std::vector<Vec3> nb_f(s.nb.size());  // versions before 7: one force per entry
  for (size_t k = 0; k < nb_f.size(); ++k)
    if (s.nb.touching[k]) nb_f[k] = s.nb.force(k);
  // the torques on j per entry, where the law had a rolling model (read past since session 23:
  // a value of its own here shows that nothing of it is used)
  const std::vector<Vec3> nb_tj(s.nb.roll.size(), Vec3{1, 2, 3});
  put_vec(out, nb_f); put_vec(out, nb_tj);
  put_vec(out, s.nb.touching); put_vec(out, s.nb.rev_start); put_vec(out, s.nb.rev_k); put_vec(out, s.nb.ref_pos);
  const uint64_t sum = fnv64(out.data(), out.size());
  put_bytes(out, &sum, sizeof sum);
  return out;
}

// the same content; same_layout: the wall-slot pool too, block for block
void expect_same(const State& a, const State& b, bool same_layout) {
  EXPECT_EQ(state_hash(a), state_hash(b));
  std::vector<uint32_t> ka, kb;
  std::vector<contact::History> ha, hb;
  std::vector<Vec3> ra, rb;
  a.walls.to_dense(ka, ha, ra);
  b.walls.to_dense(kb, hb, rb);
  EXPECT_EQ(ka, kb);
  ASSERT_EQ(ha.size(), hb.size());
  EXPECT_EQ(0, std::memcmp(ha.data(), hb.data(), ha.size() * sizeof(contact::History)));
  ASSERT_EQ(ra.size(), rb.size());
  EXPECT_EQ(0, std::memcmp(ra.data(), rb.data(), ra.size() * sizeof(Vec3)));
  if (same_layout) {
    EXPECT_EQ(a.walls.block, b.walls.block);
    EXPECT_EQ(a.walls.key, b.walls.key);
    EXPECT_EQ(a.walls.free_blocks, b.walls.free_blocks);
  }
  EXPECT_STREQ(b.walls.check(b.n_spheres()), "");
  const std::vector<contact::History> pa = dense_histories(a.nb), pb = dense_histories(b.nb);
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(0, std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(contact::History)));
  if (same_layout) {
    EXPECT_EQ(a.nb.slots.of, b.nb.slots.of);
    EXPECT_EQ(a.nb.slots.free, b.nb.slots.free);
  }
  EXPECT_STREQ(b.nb.slots.check(), "");
  EXPECT_EQ(a.nb.j, b.nb.j);
  ASSERT_EQ(a.nb.roll.size(), b.nb.roll.size());
  EXPECT_EQ(0, std::memcmp(a.nb.roll.data(), b.nb.roll.data(), a.nb.roll.size() * sizeof(Vec3)));
  EXPECT_EQ(a.nb.touching, b.nb.touching);
  EXPECT_EQ(a.sphere_force.size(), b.sphere_force.size());
}

TEST(StateIo, RoundTripIsBitIdenticalWithWallSlotsInUse) {
  auto w = stepped_packing();
  const State& s = w->state();
  EXPECT_GE(s.walls.slots_in_use(), 2u);
  EXPECT_LT(s.walls.n_blocks(), s.n_spheres());  // only spheres at a wall own slots
  std::string data;
  write_state(s, data);
  State back;
  size_t pos = 0;
  read_state(data, pos, back, "mem");
  EXPECT_EQ(pos, data.size());
  expect_same(s, back, true);
  EXPECT_GT(s.nb.skin, 0.0);
  EXPECT_EQ(back.nb.skin, s.nb.skin);  // the list's skin travels with it (version 8)
}

class OldVersion : public ::testing::TestWithParam<uint32_t> {};

TEST_P(OldVersion, FileReadsIntoTheSameState) {
  auto w = stepped_packing();
  const std::string data = old_version(w->state(), GetParam());
  State back;
  size_t pos = 0;
  read_state(data, pos, back, "old.state");
  EXPECT_EQ(pos, data.size());
  expect_same(w->state(), back, false);
  EXPECT_EQ(back.nb.skin, 0.0);  // not in files before version 8: not known
  // and it steps on exactly as the original does
  World again(w->model());
  again.state() = back;
  again.set_ready();
  const int64_t builds = back.nb.builds;
  w->run(200);
  again.run(200);
  EXPECT_EQ(state_hash(w->state()), state_hash(again.state()));
  EXPECT_GT(again.state().nb.builds, builds);  // a list of unknown skin is rebuilt at once
  EXPECT_EQ(again.state().nb.skin, again.model().stepping.skin);
}

INSTANTIATE_TEST_SUITE_P(StateIo, OldVersion, ::testing::Values(2u, 3u, 6u));

TEST(StateIo, CorruptOrFutureFilesAreClearErrors) {
  auto w = stepped_packing();
  std::string data;
  write_state(w->state(), data);
  State back;
  size_t pos = 0;
  std::string flipped = data;
  flipped[data.size() / 2] ^= 1;
  try {
    read_state(flipped, pos, back, "bed.state");
    FAIL() << "a flipped byte was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bed.state"), std::string::npos);
  }
  std::string future = data;
  const uint32_t v = 99;
  std::memcpy(&future[8], &v, sizeof v);
  pos = 0;
  EXPECT_THROW(read_state(future, pos, back, "bed.state"), InputError);
  pos = 0;
  EXPECT_THROW(read_state(data.substr(0, data.size() - 9), pos, back, "bed.state"), InputError);
}

}  // namespace
