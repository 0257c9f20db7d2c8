// The close list (engine/core/close_list.h): the pair rows test only its entries, and that
// changes no bit. Checked on settling packings of spheres and dimers (the lanes' law, the scalar
// path, the generic law with rolling), calm ones (their velocities scaled down to ~0.5 mm/s: the
// close list is used) and fast ones (~1 m/s: it is given up): the state hashes with and without
// it are equal; at every step every entry it leaves out is beyond its reach and holds no pair
// slot (what makes leaving it out exact); its skin adapts to how long it lasts (drifting
// packings without gravity); and given up again and again, it waits longer each time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/core/close_list.h"
#include "engine/core/hash.h"
#include "engine/core/integrate.h"
#include "engine/core/neighbours.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

test::PackingSpec spec_of(bool close, bool lanes, bool rolling) {
  test::PackingSpec spec;
  spec.seed = 31;
  spec.spacing = 24e-6;
  spec.layers = 5;
  spec.shapes = {{{{0, 0, 0}, 9e-6}}, {{{0, 0, 0}, 11e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
  spec.close_list = close;
  spec.contact_lane_width = lanes ? 8 : 0;
  spec.rolling = rolling;
  return spec;
}

// The packing with its clumps' velocities and spins scaled by `f`.
std::unique_ptr<World> packing(const test::PackingSpec& spec, double f) {
  auto w = test::small_packing(spec);
  State& s = w->state();
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    s.vel[c] = f * s.vel[c];
    s.omega[c] = f * s.omega[c];
    s.angmom[c] = f * s.angmom[c];
  }
  return w;
}

// Every entry the close list leaves out is beyond its reach (as the pair rows test it) and
// holds no slot; returns the number of entries it left out (0 where it is not valid).
size_t check_left_out(const World& w) {
  const CloseList& c = w.close_list();
  const State& s = w.state();
  const NeighbourList& nb = s.nb;
  if (!c.valid) return 0;
  const double width = w.model().domain.periodic_y ? w.model().domain.width : 0.0;
  const double range = w.model().interaction_range;
  size_t left_out = 0;
  for (size_t i = 0; i < s.n_spheres(); ++i) {
    uint32_t q = c.start[i];
    for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
      if (q < c.start[i + 1] && c.k[q] == k) {
        ++q;
        continue;
      }
      ++left_out;
      const uint32_t j = nb.j[k];
      Vec3 d = s.sphere_pos[i] - s.sphere_pos[j];
      d.y = min_image(d.y, width);
      const double reach = s.sphere_radius[i] + s.sphere_radius[j] + range;
      EXPECT_GE(norm2(d), reach * reach) << "step " << s.step << " entry " << k << " (" << i << ", " << j << ")";
      EXPECT_EQ(nb.slots.of[k], 0u) << "step " << s.step << " entry " << k;
      if (::testing::Test::HasFailure()) return left_out;
    }
    EXPECT_EQ(q, c.start[i + 1]) << "row " << i << ": its close entries are not its entries in order";
  }
  return left_out;
}

}  // namespace

TEST(CloseList, TheStateHashIsTheSameWithAndWithoutIt) {
  const bool avx2 = cpu_has_avx2();
  for (const auto& [lanes, rolling] : {std::pair{true, false}, std::pair{false, false}, std::pair{false, true}}) {
    if (lanes && !avx2) continue;
    for (const double f : {1e-3, 1.0}) {
      uint64_t h[2];
      int valid = 0;
      for (const bool close : {false, true}) {
        const auto w = packing(spec_of(close, lanes, rolling), f);
        for (int k = 0; k < 1500; ++k) {
          w->step();
          valid += w->close_list().valid;
        }
        h[close] = state_hash(w->state());
      }
      EXPECT_EQ(h[0], h[1]) << "lanes " << lanes << " rolling " << rolling << " velocities x " << f;
      if (f < 1) {
        EXPECT_GT(valid, 1000) << "the close list was hardly used: the run did not test it";
      }
    }
  }
}

TEST(CloseList, EveryEntryItLeavesOutIsFarAndHoldsNoSlot) {
  const auto w = packing(spec_of(true, cpu_has_avx2(), false), 1e-3);
  size_t left_out = 0, valid_steps = 0, entries = 0;
  int64_t moved_out = 0, last_builds = 0;
  for (int step = 0; step < 1500 && !::testing::Test::HasFailure(); ++step) {
    const int64_t list_builds = w->state().nb.builds;
    w->step();
    const CloseList& c = w->close_list();
    // a build not caused by a rebuild of the list: the spheres moved out of the last one
    if (c.builds > last_builds && w->state().nb.builds == list_builds && last_builds > 0) ++moved_out;
    last_builds = c.builds;
    left_out += check_left_out(*w);
    valid_steps += c.valid;
    entries += w->state().nb.size();
  }
  std::printf("close list valid %zu of 1500 steps, left out %.1f %% of the entries, %lld builds on moves, skin %.4g of the list's\n",
              valid_steps, 100.0 * static_cast<double>(left_out) / static_cast<double>(entries),
              static_cast<long long>(moved_out), w->close_list().fraction);
  EXPECT_GT(valid_steps, 1000u);
  EXPECT_GT(left_out, entries / 4);  // it leaves many out: the check above looked at them
  EXPECT_GT(moved_out, 10);          // and it expired on the spheres' moves, often
}

// Its skin adapts to how long it lasts: in a packing without gravity whose clumps drift at
// constant velocities (~5 mm/s, or 10x that) until they touch, the close lists' lives settle
// within [kCloseShortLife, kCloseLongLife] (give or take a factor 2: the skin moves in factors
// of 2) at a skin that is smaller for the slow drift than for the fast one.
TEST(CloseList, ItsSkinFollowsHowLongItLasts) {
  double fraction[2];
  for (const int fast : {0, 1}) {
    test::PackingSpec spec = spec_of(true, cpu_has_avx2(), false);
    spec.gravity = false;
    spec.spacing = 30e-6;  // no two spheres touch at first,
    spec.z0 = 20e-6;       // nor the floor
    const auto w = packing(spec, fast ? 1e-1 : 1e-2);
    for (int step = 0; step < 3000; ++step) w->step();
    const CloseList& c = w->close_list();
    fraction[fast] = c.fraction;
    std::printf("drift x %s: close skin %.4g of the list's skin, the last one lasted %lld steps\n",
                fast ? "1e-1" : "1e-2", c.fraction, static_cast<long long>(c.last_life));
    EXPECT_GE(c.fraction, kCloseFractionMin);
    EXPECT_LE(c.fraction, kCloseFractionMax);
    EXPECT_GE(c.last_life, kCloseShortLife / 2);
    EXPECT_LE(c.last_life, 2 * kCloseLongLife);
  }
  EXPECT_LT(fraction[0], fraction[1]);
}

// Where it gives itself up again and again (the fast packing: the spheres expire a close list
// within a few steps at a skin that keeps most of the list), it waits 1, 2, 4 ... 32 list builds
// before it tries again: fewer close builds than list builds.
TEST(CloseList, GivenUpItWaitsLongerEachTime) {
  const auto w = packing(spec_of(true, cpu_has_avx2(), false), 1.0);
  int max_give_ups = 0;
  for (int step = 0; step < 3000; ++step) {
    w->step();
    max_give_ups = std::max(max_give_ups, w->close_list().give_ups);
  }
  const int64_t list_builds = w->state().nb.builds, close_builds = w->close_list().builds;
  std::printf("list builds %lld, close builds %lld, give-ups in a row up to %d\n", static_cast<long long>(list_builds),
              static_cast<long long>(close_builds), max_give_ups);
  EXPECT_GE(max_give_ups, 3);
  EXPECT_LT(close_builds, list_builds);
}
