// Spatial order (engine/core/spatial_order.cpp): relabelling clumps must not change the physics.
// A packing with JKR bonds, tangential springs and rolling springs is stepped, relabelled
// (reversed: every pair's order flips, so every history is negated; and at random), stepped on,
// and compared clump by clump with the same packing stepped without relabelling. The check can
// fail: the same relabelling with the contact history dropped moves the clumps 100x further.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "engine/core/hash.h"
#include "engine/core/spatial_order.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

test::PackingSpec spec() {
  test::PackingSpec s;
  s.seed = 11;
  s.spacing = 26e-6;
  s.layers = 3;
  s.rolling = true;  // rolling springs in the history too
  s.shapes = {{{{0, 0, 0}, 10e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
  return s;
}

// Largest distance (m) between clump k of b and clump order[k] of a.
double max_deviation(const State& a, const State& b, const std::vector<uint32_t>& order) {
  double d = 0;
  for (size_t k = 0; k < order.size(); ++k) d = std::max(d, norm(a.pos[order[k]] - b.pos[k]));
  return d;
}

double history_size(const State& s) {
  double h = 0;
  for (size_t k = 0; k < s.nb.size(); ++k) h += norm(s.nb.history(k).tangential);
  return h;
}
double rolling_size(const State& s) {
  double h = 0;
  for (const Vec3& r : s.nb.roll) h += norm(r);
  return h;
}

struct Outcome {
  double deviation;        // m, after the steps that follow the relabelling
  double deviation_nohist; // m, the same with the history dropped at the relabelling
};

Outcome relabel_and_compare(const std::vector<uint32_t>& order, int before, int after) {
  auto a = test::small_packing(spec());
  a->run(before);
  EXPECT_GT(history_size(a->state()), 0.0);  // springs are loaded: the history matters
  EXPECT_GT(rolling_size(a->state()), 0.0);
  auto b = std::make_unique<World>(a->model());
  b->state() = a->state();
  b->set_ready();
  auto c = std::make_unique<World>(a->model());
  c->state() = a->state();
  c->set_ready();
  permute_clumps(b->model(), b->state(), order);
  permute_clumps(c->model(), c->state(), order);
  for (auto& h : c->state().nb.slots.hist) h = contact::History{};
  for (auto& r : c->state().nb.roll) r = {};
  for (auto& h : c->state().walls.hist) h = contact::History{};
  for (auto& r : c->state().walls.roll) r = {};
  a->run(after);
  b->run(after);
  c->run(after);
  return {max_deviation(a->state(), b->state(), order), max_deviation(a->state(), c->state(), order)};
}

TEST(SpatialOrder, ReversedLabelsFollowTheSameTrajectoryWithEveryHistoryNegated) {
  const size_t n = test::small_packing(spec())->state().n_clumps();
  std::vector<uint32_t> rev(n);
  for (size_t k = 0; k < n; ++k) rev[k] = static_cast<uint32_t>(n - 1 - k);
  const Outcome o = relabel_and_compare(rev, 1500, 500);
  std::printf("reversed labels: deviation %.3g m; with the history dropped %.3g m\n", o.deviation, o.deviation_nohist);
  // rounding differences only (the summation order): far below a nanometre after 500 steps
  EXPECT_LT(o.deviation, 1e-12);
  EXPECT_GT(o.deviation_nohist, 100 * std::max(o.deviation, 1e-14));
}

TEST(SpatialOrder, RandomLabelsFollowTheSameTrajectory) {
  const size_t n = test::small_packing(spec())->state().n_clumps();
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 g(3);
  std::shuffle(order.begin(), order.end(), g);
  const Outcome o = relabel_and_compare(order, 1500, 500);
  std::printf("random labels: deviation %.3g m; with the history dropped %.3g m\n", o.deviation, o.deviation_nohist);
  EXPECT_LT(o.deviation, 1e-12);
  EXPECT_GT(o.deviation_nohist, 100 * std::max(o.deviation, 1e-14));
}

TEST(SpatialOrder, SpheresWallSlotsAndListFollowTheirClumps) {
  auto w = test::small_packing(spec());
  w->run(1500);
  const State before = w->state();
  const size_t n = before.n_clumps();
  std::vector<uint32_t> order(n);
  for (size_t k = 0; k < n; ++k) order[k] = static_cast<uint32_t>((k * 7 + 3) % n);  // n = 192: 7 is coprime
  State s = before;
  permute_clumps(w->model(), s, order);
  size_t wall_hist = 0;
  std::vector<uint32_t> kb, ks;
  std::vector<contact::History> hb, hs;
  std::vector<Vec3> rb, rs;
  before.walls.to_dense(kb, hb, rb);
  s.walls.to_dense(ks, hs, rs);
  EXPECT_STREQ(s.walls.check(s.n_spheres()), "");
  for (size_t k = 0; k < n; ++k) {
    const uint32_t c = order[k];
    ASSERT_EQ(s.clump_type[k], before.clump_type[c]);
    ASSERT_EQ(s.clump_first_sphere[k + 1] - s.clump_first_sphere[k], before.clump_first_sphere[c + 1] - before.clump_first_sphere[c]);
    for (int q = 0; q < s.clump_first_sphere[k + 1] - s.clump_first_sphere[k]; ++q) {
      const size_t sn = static_cast<size_t>(s.clump_first_sphere[k] + q), so = static_cast<size_t>(before.clump_first_sphere[c] + q);
      ASSERT_EQ(s.sphere_clump[sn], static_cast<int>(k));
      ASSERT_EQ(s.sphere_pos[sn].x, before.sphere_pos[so].x);
      ASSERT_EQ(s.sphere_force[sn].z, before.sphere_force[so].z);
      for (int slot = 0; slot < kWallSlots; ++slot) {
        ASSERT_EQ(ks[sn * kWallSlots + slot], kb[so * kWallSlots + slot]);
        ASSERT_EQ(hs[sn * kWallSlots + slot].tangential.x, hb[so * kWallSlots + slot].tangential.x);
        wall_hist += ks[sn * kWallSlots + slot] != 0;
      }
    }
  }
  std::printf("wall slots in use: %zu\n", wall_hist);
  EXPECT_GT(wall_hist, 0u);  // the first spheres have reached the floor: slots are in use
  // the list: same entries, rows sorted, j > i, the reverse index consistent
  ASSERT_EQ(s.nb.size(), before.nb.size());
  for (size_t i = 0; i + 1 < s.nb.start.size(); ++i)
    for (uint32_t k = s.nb.start[i]; k < s.nb.start[i + 1]; ++k) {
      ASSERT_GT(s.nb.j[k], i);
      if (k > s.nb.start[i]) {
        ASSERT_GT(s.nb.j[k], s.nb.j[k - 1]);
      }
    }
  for (size_t q = 0; q + 1 < s.nb.rev_start.size(); ++q)
    for (uint32_t r = s.nb.rev_start[q]; r < s.nb.rev_start[q + 1]; ++r) {
      ASSERT_EQ(s.nb.j[s.nb.rev_k[r]], q);
    }
  // a permutation and its inverse give the state back, bit for bit
  std::vector<uint32_t> inv(n);
  for (size_t k = 0; k < n; ++k) inv[order[k]] = static_cast<uint32_t>(k);
  permute_clumps(w->model(), s, inv);
  EXPECT_EQ(state_hash(s), state_hash(before));
  EXPECT_EQ(s.nb.j, before.nb.j);
  for (size_t k = 0; k < s.nb.size(); ++k) {
    ASSERT_EQ(s.nb.history(k).tangential.x, before.nb.history(k).tangential.x);
    ASSERT_EQ(s.nb.roll[k].y, before.nb.roll[k].y);
    ASSERT_EQ(s.nb.history(k).bonded, before.nb.history(k).bonded);
    ASSERT_EQ(s.nb.touching[k], before.nb.touching[k]);
    if (s.nb.touching[k]) {
      ASSERT_EQ(s.nb.force(k).z, before.nb.force(k).z);
    }
  }
}

TEST(SpatialOrder, MortonOrderVisitsTheCellsOfACubeInZOrderAndKeepsNeighboursClose) {
  // eight clumps at the corners of a cube of cells, added in reverse Z order
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({"hertz", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, 1e-6}});
  m.types.push_back(t);
  World w(m);
  for (int k = 7; k >= 0; --k) w.add_clump(0, {1e-5 * (k & 1), 1e-5 * ((k >> 1) & 1), 1e-5 * ((k >> 2) & 1)});
  const std::vector<uint32_t> order = morton_clump_order(w.model(), w.state(), 1e-5);
  for (uint32_t k = 0; k < 8; ++k) EXPECT_EQ(order[k], 7 - k) << k;

  // a shuffled packing of one kind of clump: after the sort the list's partners are much closer
  // in memory (two kinds are sorted one after the other: the next test)
  test::PackingSpec one_kind = spec();
  one_kind.shapes = {spec().shapes[1]};
  one_kind.spacing = 16e-6;  // every neighbour in reach, not only those along x
  auto p = test::small_packing(one_kind);
  p->prepare();
  const size_t n = p->state().n_clumps();
  std::vector<uint32_t> shuffle(n);
  std::iota(shuffle.begin(), shuffle.end(), 0u);
  std::mt19937_64 g(5);
  std::shuffle(shuffle.begin(), shuffle.end(), g);
  permute_clumps(p->model(), p->state(), shuffle);
  auto spread = [](const State& s) {
    double d = 0;
    for (size_t i = 0; i + 1 < s.nb.start.size(); ++i)
      for (uint32_t k = s.nb.start[i]; k < s.nb.start[i + 1]; ++k) d += static_cast<double>(s.nb.j[k] - i);
    return d / static_cast<double>(s.nb.size());
  };
  const double shuffled = spread(p->state());
  EXPECT_TRUE(sort_clumps_spatially(p->model(), p->state()));
  const double sorted = spread(p->state());
  std::printf("mean index distance of list partners: shuffled %.1f, Morton %.1f (of %zu spheres)\n", shuffled, sorted,
              p->state().n_spheres());
  EXPECT_LT(sorted, 0.5 * shuffled);
  EXPECT_FALSE(sort_clumps_spatially(p->model(), p->state()));  // sorted already: nothing to do
}

TEST(SpatialOrder, PlainSpheresComeFirstThenTheOtherClumpsEachKindInZOrder) {
  // at each corner of a cube of cells a plain sphere and a two-sphere clump, added in reverse Z
  // order and the two kinds interleaved: the sort puts the eight plain spheres first, in Z order,
  // then the eight clumps, in Z order (one curve through both would interleave them again)
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({"hertz", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType plain, pair;
  plain.shape = make_clump_template({{{0, 0, 0}, 1e-6}});
  pair.shape = make_clump_template({{{-1e-6, 0, 0}, 1e-6}, {{1e-6, 0, 0}, 1e-6}});
  m.types = {plain, pair};
  World w(m);
  ASSERT_TRUE(w.model().types[0].plain_sphere());
  ASSERT_FALSE(w.model().types[1].plain_sphere());
  for (int k = 7; k >= 0; --k) {
    const Vec3 corner{1e-4 * (k & 1), 1e-4 * ((k >> 1) & 1), 1e-4 * ((k >> 2) & 1)};
    w.add_clump(1, corner + Vec3{0, 0, 3e-6});  // added first at its corner: index 2 (7 - k)
    w.add_clump(0, corner);                       // index 2 (7 - k) + 1
  }
  const std::vector<uint32_t> order = morton_clump_order(w.model(), w.state(), 1e-4);
  for (uint32_t k = 0; k < 8; ++k) {
    EXPECT_EQ(order[k], 2 * (7 - k) + 1) << "plain sphere at corner " << k;
    EXPECT_EQ(order[8 + k], 2 * (7 - k)) << "two-sphere clump at corner " << k;
  }
}

TEST(SpatialOrder, BadOrderIsRefused) {
  auto w = test::small_packing(spec());
  State& s = w->state();
  std::vector<uint32_t> order(s.n_clumps(), 0);
  EXPECT_THROW(permute_clumps(w->model(), s, order), std::invalid_argument);
  order.resize(3);
  EXPECT_THROW(permute_clumps(w->model(), s, order), std::invalid_argument);
}

}  // namespace
