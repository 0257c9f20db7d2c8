// The neighbour list (engine/core/neighbours.cpp) keeps per-pair contact history:
// - across rebuilds: forcing a rebuild every step mid-contact gives bit-identical results to a
//   run without rebuilds (and dropping the list instead changes them: the check can fail);
// - across the periodic boundary: a clump crossing y = W keeps its contact and history, and
//   the contact force follows the same history as the same pair placed away from the boundary.
// The contact: a sphere bonded by JKR to one sphere of a two-sphere clump, both moving in y,
// the sphere also sliding slowly in x, so the Mindlin spring loads and then slides.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/neighbours.h"
#include "engine/core/state_io.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

constexpr double kR = 10e-6, kW = 100e-6;

Model pair_model(double skin) {
  Model m;
  Material mat;
  mat.gamma = 1.4e-3;
  mat.friction = 0.5;
  mat.restitution = 0.5;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType dimer, ball;
  dimer.shape = make_clump_template({{{0, -6e-6, 0}, kR}, {{0, 6e-6, 0}, kR}});
  ball.shape = make_clump_template({{{0, 0, 0}, kR}});
  m.types = {dimer, ball};
  m.domain.periodic_y = true;
  m.domain.width = kW;
  m.stepping.dt = 2e-8;
  m.stepping.gravity = {0, 0, 0};
  m.stepping.skin = skin;
  return m;
}

// Adds the dimer (axis along y) at y0 and the ball on top of its +y sphere, slightly pressed.
void add_pair(World& w, double y0, double vy) {
  // the principal x axis of the dimer is its long axis: turn it onto y
  w.add_clump(0, {50e-6, y0, 50e-6}, axis_angle({0, 0, 1}, std::numbers::pi / 2), {0, vy, 0});
  // the +y sphere of the dimer, wherever the template's principal frame put it
  const State& s = w.state();
  const Vec3 top = s.sphere_pos[0].y > s.sphere_pos[1].y ? s.sphere_pos[0] : s.sphere_pos[1];
  w.add_clump(1, top + Vec3{0, 0, 2 * kR - 2e-9}, {}, {2e-3, vy, 0});
}

TEST(Neighbours, ForcedRebuildsMidContactKeepHistoryBitIdentical) {
  const int steps = 3000;
  auto run = [&](int mode) {  // 0: plain, 1: forced rebuild each step, 2: list dropped each step
    World w(pair_model(0));
    add_pair(w, 30e-6, 0.0);
    w.prepare();
    double ft_max = 0;
    for (int k = 0; k < steps; ++k) {
      w.step();
      if (mode == 1) update_neighbours(w.model(), w.state(), true);
      if (mode == 2) w.state().nb.valid = false, w.invalidate();
      for (const auto& h : w.state().nb.slots.hist) ft_max = std::max(ft_max, norm(h.tangential));
    }
    return std::make_pair(state_hash(w.state()), ft_max);
  };
  const auto plain = run(0), rebuilt = run(1), dropped = run(2);
  std::printf("rebuild: hash plain %s, rebuilt every step %s, list dropped %s; max |d_t| %.3g m\n",
              hash_hex(plain.first).c_str(), hash_hex(rebuilt.first).c_str(),
              hash_hex(dropped.first).c_str(), plain.second);
  EXPECT_GT(plain.second, 0.0);  // the tangential history was loaded
  EXPECT_EQ(plain.first, rebuilt.first);
  EXPECT_NE(plain.first, dropped.first);  // losing the history shows
}

// The skin decides which pairs the list holds and when it is rebuilt, never a force: entries
// beyond contact carry no history and add nothing, so a packing settling with JKR, friction and
// rolling springs follows the same trajectory bit for bit with skins of 0.1 to 1.6 x the
// smallest radius, rebuilt 4x more or less often (why run.skin_over_rmin is a speed setting
// that the caches leave out of their keys). Fails if a rebuild dropped or reset a contact that
// still acts, or an entry beyond contact changed a sum.
TEST(Neighbours, TheSkinChangesTheRebuildsButNotTheTrajectory) {
  auto run = [](double skin_over_rmin, bool rolling) {
    test::PackingSpec spec;
    spec.layers = 3;
    spec.rolling = rolling;
    spec.shapes = {{{{0, 0, 0}, 10e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
    spec.skin = skin_over_rmin * 7e-6;
    const auto w = test::small_packing(spec);
    size_t touching = 0;
    for (int k = 0; k < 1500; ++k) {
      w->step();
      for (uint8_t t : w->state().nb.touching) touching += t;
    }
    return std::make_tuple(state_hash(w->state()), w->state().nb.builds, w->state().nb.size(), touching);
  };
  for (const bool rolling : {false, true}) {
    const auto base = run(0.4, rolling);
    EXPECT_GT(std::get<3>(base), 2000u);  // the packing is in contact
    for (const double f : {0.1, 1.6}) {
      const auto other = run(f, rolling);
      std::printf("skin %.1f x r_min, rolling %d: hash %s (0.4: %s), %zu builds (%zu), %zu entries (%zu)\n", f,
                  rolling, hash_hex(std::get<0>(other)).c_str(), hash_hex(std::get<0>(base)).c_str(),
                  static_cast<size_t>(std::get<1>(other)), static_cast<size_t>(std::get<1>(base)), std::get<2>(other),
                  std::get<2>(base));
      EXPECT_EQ(std::get<0>(other), std::get<0>(base));
      EXPECT_EQ(std::get<3>(other), std::get<3>(base));  // the same contacts, step by step
      if (f < 0.4) {
        EXPECT_GT(std::get<1>(other), std::get<1>(base));
      } else {
        EXPECT_LT(std::get<1>(other), std::get<1>(base));
        EXPECT_GT(std::get<2>(other), std::get<2>(base));
      }
    }
  }
}

// A list is trusted for its own skin (NeighbourList::skin), not the model's: a state whose list
// was built with a small skin, continued by a World with a larger one (a resume or a cached bed
// with another run.skin_over_rmin, a speed-only key the caches leave out of their keys; or the
// skin's tuner), must rebuild before a pair it does not hold can touch. Two balls approach
// head-on from a gap the small skin leaves out of the list and the large one would not
// have rebuilt for; written to a state file and read back, as a checkpoint. Without the list's
// own skin the second World misses the contact and the balls pass through each other (checked).
TEST(Neighbours, AListIsTrustedForItsOwnSkinNotTheModels) {
  auto model = [](double skin) {
    Model m = pair_model(skin);
    m.domain.periodic_y = false;
    return m;
  };
  const double small = 0.05 * kR, large = 2.0 * kR, gap = 0.5 * kR;  // gap: within the large skin only
  auto start = [&](World& w) {
    w.add_clump(1, {50e-6, 30e-6, 50e-6}, {}, {0.05, 0, 0});
    w.add_clump(1, {50e-6 + 2 * kR + gap, 30e-6, 50e-6}, {}, {-0.05, 0, 0});
  };
  World a(model(small));
  start(a);
  a.prepare();
  ASSERT_EQ(a.state().nb.size(), 0u);  // beyond the small skin: not listed
  std::string data;
  write_state(a.state(), data);
  World b(model(large));
  size_t pos = 0;
  read_state(data, pos, b.state(), "checkpoint");
  EXPECT_EQ(b.state().nb.skin, small);
  b.set_ready();
  for (int k = 0; k < 4000; ++k) {  // 0.1 m/s closing: the gap in ~2,500 steps
    a.step();
    b.step();
  }
  // a: they met (centres 2 R less a small overlap or more apart; passing through, 1.7 R)
  EXPECT_GT(a.state().pos[1].x - a.state().pos[0].x, 1.95 * kR);
  EXPECT_EQ(state_hash(a.state()), state_hash(b.state()));
}

// Adding clumps mid-run (pouring, insertion) appends spheres; the contacts of the clumps already
// there must keep their history. The pair's tangential displacement right after the (far away,
// never touching) clump is added, and the pair's motion after, match a run without it: the only
// difference allowed is the first half-kick after the addition, whose forces World::prepare()
// recomputes (relative 1e-6).
TEST(Neighbours, AddingAClumpMidContactKeepsTheOtherContactsHistory) {
  struct Out {
    double dt_after_add;  // m, |tangential displacement| of the pair one step after the addition
    double dt_scale;      // m, its largest value before
    Vec3 dpos;            // m, ball relative to dimer at the end
    Vec3 vrel;            // m/s, ball velocity relative to the dimer at the end
  };
  auto run = [&](bool add) {
    World w(pair_model(0));
    add_pair(w, 30e-6, 0.0);
    Out o{0, 0, {}, {}};
    const State& s = w.state();
    for (int k = 0; k < 1500; ++k) {
      w.step();
      for (const auto& h : s.nb.slots.hist) o.dt_scale = std::max(o.dt_scale, norm(h.tangential));
    }
    if (add) w.add_clump(1, {50e-6, 30e-6, 500e-6});
    w.step();
    for (size_t e = 0; e < s.nb.size(); ++e)
      if (s.nb.touching[e]) o.dt_after_add = std::max(o.dt_after_add, norm(s.nb.history(e).tangential));
    w.run(1500);
    o.dpos = s.pos[1] - s.pos[0];
    o.vrel = s.vel[1] - s.vel[0];
    return o;
  };
  const Out plain = run(false), added = run(true);
  std::printf("add_clump: |d_t| after the addition %.6e m (without %.6e m, scale %.3e m); end "
              "relative velocity difference %.3e of %.3e m/s\n",
              added.dt_after_add, plain.dt_after_add, plain.dt_scale, norm(added.vrel - plain.vrel),
              norm(plain.vrel));
  ASSERT_GT(plain.dt_scale, 0.0);
  EXPECT_LT(std::abs(added.dt_after_add - plain.dt_after_add), 1e-6 * plain.dt_scale);
  EXPECT_LT(norm(added.dpos - plain.dpos), 1e-6 * 2e-9);  // of the pair's overlap
  EXPECT_LT(norm(added.vrel - plain.vrel), 1e-6 * norm(plain.vrel));
}

struct Trace {
  std::vector<Vec3> force;  // N, contact force on the ball per step
  std::vector<double> dt_mag;  // m, |tangential displacement| of the listed pair
  int crossings = 0;        // steps where a sphere's y wrapped
  long builds = 0;
};

Trace trace(double y0, int steps) {
  World w(pair_model(0));
  add_pair(w, y0, 0.5);
  w.prepare();
  Trace t;
  const State& s = w.state();
  double prev_y = s.pos[0].y;
  for (int k = 0; k < steps; ++k) {
    w.step();
    t.force.push_back(s.sphere_force[2]);
    double d = 0;
    for (size_t e = 0; e < s.nb.size(); ++e)
      if (s.nb.touching[e]) d = std::max(d, norm(s.nb.history(e).tangential));
    t.dt_mag.push_back(d);
    if (std::abs(s.pos[0].y - prev_y) > 0.5 * kW) ++t.crossings;
    prev_y = s.pos[0].y;
  }
  t.builds = s.nb.builds;
  return t;
}

TEST(Neighbours, ClumpCrossingPeriodicBoundaryKeepsContactAndHistory) {
  const int steps = 6000;  // 1.2e-4 s at 0.5 m/s: 60 um of travel
  const Trace cross = trace(kW - 25e-6, steps);  // crosses y = W after ~25 um
  const Trace away = trace(0.5 * kW - 25e-6, steps);
  ASSERT_GE(cross.crossings, 1);
  ASSERT_EQ(away.crossings, 0);
  double fmax = 0, worst = 0, dmax = 0, worst_d = 0;
  for (int k = 0; k < steps; ++k) {
    fmax = std::max(fmax, norm(away.force[k]));
    dmax = std::max(dmax, away.dt_mag[k]);
  }
  int lost = 0;
  for (int k = 0; k < steps; ++k) {
    worst = std::max(worst, norm(cross.force[k] - away.force[k]));
    worst_d = std::max(worst_d, std::abs(cross.dt_mag[k] - away.dt_mag[k]));
    if (norm(cross.force[k]) == 0) ++lost;
  }
  std::printf("periodic: %d crossing(s), %ld list builds; max force difference %.3e of %.3e N, "
              "history difference %.3e of %.3e m, %d steps without contact (tol 1e-6 rel)\n",
              cross.crossings, cross.builds, worst, fmax, worst_d, dmax, lost);
  EXPECT_GT(dmax, 0.0);
  EXPECT_EQ(lost, 0);
  EXPECT_LT(worst, 1e-6 * fmax);
  EXPECT_LT(worst_d, 1e-6 * dmax);
}


// The list holds exactly the pairs within their cutoff (R_i + R_j + interaction range + skin),
// j > i of another clump, against all pairs tested one by one: a bed of spheres from 1 to 6
// units of radius (so the grid's cells, sized for the largest, are large for most spheres and
// the search skips the stencil's cells beyond a small sphere's reach) and of dimers (pairs in
// one clump are left out), periodic in y over 3, 4 or 7 cells and not periodic, several seeds.
// Fails if the search skips a cell that holds a partner (e.g. a reach without the largest
// radius), takes one beyond the cutoff, or loses a pair across the periodic boundary.
TEST(Neighbours, TheListHoldsExactlyThePairsWithinTheirCutoff) {
  const double unit = 2e-6;
  size_t pairs_seen = 0, small_far_cells = 0;
  for (const double width_cells : {0.0, 3.0, 4.0, 7.0}) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      Model m = pair_model(0.3 * unit);
      m.types.clear();
      for (const double r : {1.0, 1.5, 2.5, 6.0}) {
        ClumpType t;
        t.shape = make_clump_template({{{0, 0, 0}, r * unit}});
        m.types.push_back(t);
      }
      ClumpType dimer;
      dimer.shape = make_clump_template({{{-1.2 * unit, 0, 0}, 1.5 * unit}, {{1.2 * unit, 0, 0}, 1.5 * unit}});
      m.types.push_back(dimer);
      const double cell = 2 * 6 * unit;  // ~ the grid's cell (2 r_max + range + skin)
      m.domain.periodic_y = width_cells > 0;
      m.domain.width = width_cells > 0 ? width_cells * cell + 0.5 * unit : 0.0;
      const double W = width_cells > 0 ? m.domain.width : 5 * cell;
      World w(m);
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(0, 1);
      for (int k = 0; k < 1500; ++k) {
        const int type = k % 40 == 0 ? 3 : static_cast<int>(rng() % 5 == 4 ? 4 : rng() % 3);
        w.add_clump(type, {6 * cell * u(rng), W * u(rng), 3 * cell * u(rng)},
                    normalized(Quat{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}));
      }
      State& s = w.state();
      ASSERT_TRUE(update_neighbours(w.model(), s, true));
      const double extra = w.model().interaction_range + w.model().stepping.skin;
      const double width = m.domain.periodic_y ? m.domain.width : 0.0;
      const size_t n = s.n_spheres();
      for (size_t i = 0; i < n; ++i) {
        std::vector<uint32_t> expect;
        for (size_t j = i + 1; j < n; ++j) {
          if (s.sphere_clump[j] == s.sphere_clump[i]) continue;
          Vec3 d = s.sphere_pos[i] - s.sphere_pos[j];
          d.y = min_image(d.y, width);
          const double cut = s.sphere_radius[i] + s.sphere_radius[j] + extra;
          if (norm2(d) < cut * cut) {
            expect.push_back(static_cast<uint32_t>(j));
            // a small sphere's partner beyond half a cell: where a skipped cell could lie
            if (s.sphere_radius[i] < 2 * unit && norm(d) > 0.5 * cell) ++small_far_cells;
          }
        }
        const std::vector<uint32_t> got(s.nb.j.begin() + s.nb.start[i], s.nb.j.begin() + s.nb.start[i + 1]);
        ASSERT_EQ(got, expect) << "sphere " << i << ", width " << width_cells << " cells, seed " << seed;
        pairs_seen += expect.size();
      }
    }
  }
  std::printf("neighbour list against all pairs: %zu pairs, %zu of a small sphere beyond half a cell\n", pairs_seen,
              small_far_cells);
  EXPECT_GT(pairs_seen, 30000u);
  EXPECT_GT(small_far_cells, 1000u);
}

}  // namespace
