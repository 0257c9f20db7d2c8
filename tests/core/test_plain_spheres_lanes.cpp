// engine/core/plain_spheres_lanes.cpp: eight plain spheres' half-kicks in AVX-512 lanes give the
// bits of first_half_plain_spheres / second_half_plain_spheres (which test_integrate.cpp checks
// against the general stages), with World::step's blow-up test, and decline what they must.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "engine/body/body_force.h"
#include "engine/contact/registry.h"
#include "engine/core/forces.h"
#include "engine/core/integrate.h"
#include "engine/core/world.h"

using namespace spreadlab;

namespace {

auto same = [](const auto& a, const auto& b) {  // (empty: the loads not kept; memcmp may not take null)
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0);
};

// The scalar blow-up test of World::step for clumps c0 .. c1 - 1.
long scalar_bad(const State& s, size_t c0, size_t c1, double vmax2) {
  long bad = -1;
  for (size_t c = c0; c < c1; ++c) {
    const double v2 = norm2(s.vel[c]);
    if (!(v2 <= vmax2) || !std::isfinite(s.pos[c].x + s.pos[c].y + s.pos[c].z)) bad = std::max(bad, static_cast<long>(c));
  }
  return bad;
}

// compound: the model also has a dimer (clump 16), so that the loads are kept between the
// half-kicks (stores_clump_load); else only plain spheres of two sizes (re-summed). Clumps 0-15
// are plain spheres (two octs), periodic in y, with spheres crossing y = 0 and y = W.
void plain_octs_case(bool compound) {
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({});
  m.stepping.dt = 2e-8;
  m.stepping.gravity = {0.3, -0.2, -9.81};
  m.domain.periodic_y = true;
  m.domain.width = 60e-6;
  ClumpType ball, big, dimer;
  ball.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "ball");
  big.shape = make_clump_template({{{0, 0, 0}, 14e-6}}, "big");
  dimer.shape = make_clump_template({{{-5e-6, 0, 0}, 8e-6}, {{5e-6, 0, 0}, 8e-6}}, "dimer");
  m.types = {ball, big, dimer};
  if (!compound) m.types = {ball, big};
  World w(m);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 16; ++k)
    w.add_clump(k % 3 == 0 ? 1 : 0, {40e-6 * k, 59e-6 * (0.5 + 0.5 * u(rng)), 50e-6}, Quat{},
                {1e-6 * u(rng), 2e-6 * u(rng), 1e-6 * u(rng)}, {1e-4 * u(rng), 1e-4 * u(rng), 1e-4 * u(rng)});
  w.state().pos[0].y = 59.999e-6;  // crosses y = W in its first steps
  w.state().vel[0].y = 1.0;
  w.state().pos[9].y = 0.001e-6;  // crosses y = 0
  w.state().vel[9].y = -1.0;
  w.add_clump(compound ? 2 : 0, {700e-6, 0, 50e-6}, Quat{}, {}, {});  // 16: a dimer
  for (int k = 0; k < 7; ++k) w.add_clump(0, {740e-6 + 40e-6 * k, 0, 50e-6}, Quat{}, {}, {});  // 17-23
  w.prepare();
  const Model& md = w.model();
  ASSERT_EQ(stores_clump_load(md), compound);
  State quads = w.state(), octs = w.state();
  auto contact_forces = [&](State& s, int step) {
    for (size_t i = 0; i < s.n_spheres(); ++i) {
      const double k = static_cast<double>(i + 1) * (1 + step % 7);
      s.sphere_force[i] = {1e-9 * k * u(rng), -2e-9 * u(rng), i == 3 ? -0.0 : 3e-10 * u(rng)};
      s.sphere_torque[i] = {1e-17 * k * u(rng), i == 5 ? -0.0 : -2e-17 * u(rng), 3e-17 * u(rng)};
    }
  };
  int wrapped_up = 0, wrapped_down = 0;
  const double vmax2 = 1e6;
  for (int step = 0; step < 300; ++step) {
    const double y0 = quads.pos[0].y, y9 = quads.pos[9].y;
    for (size_t c = 0; c < 16; c += 4) ASSERT_TRUE(first_half_plain_spheres(md, quads, c, c + 4));
    ASSERT_TRUE(first_half_plain_sphere_oct(md, octs, 0) && first_half_plain_sphere_oct(md, octs, 8));
    wrapped_up += quads.pos[0].y < y0 - 30e-6;
    wrapped_down += quads.pos[9].y > y9 + 30e-6;
    ASSERT_TRUE(same(quads.pos, octs.pos) && same(quads.vel, octs.vel) && same(quads.angmom, octs.angmom))
        << "first half, step " << step;
    ASSERT_TRUE(same(quads.omega, octs.omega) && same(quads.sphere_pos, octs.sphere_pos) &&
                same(quads.sphere_offset, octs.sphere_offset))
        << "first half, step " << step;
    const std::mt19937_64 keep = rng;
    contact_forces(quads, step);
    rng = keep;
    contact_forces(octs, step);
    for (size_t c = 0; c < 16; c += 4) ASSERT_TRUE(second_half_plain_spheres(md, quads, c, c + 4));
    long bad = -1;
    ASSERT_TRUE(second_half_plain_sphere_oct(md, octs, 0, vmax2, bad) &&
                second_half_plain_sphere_oct(md, octs, 8, vmax2, bad));
    ASSERT_EQ(bad, -1) << "step " << step;
    ASSERT_TRUE(same(quads.vel, octs.vel) && same(quads.angmom, octs.angmom) && same(quads.omega, octs.omega) &&
                same(quads.force, octs.force) && same(quads.torque, octs.torque))
        << "second half, step " << step;
  }
  EXPECT_GT(wrapped_up, 0);  // both wraps were exercised
  EXPECT_GT(wrapped_down, 0);
  // World::step's blow-up test: the largest flagged clump of the eight, as the scalar loop
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    double v10, z13;  // clump 10's x velocity, clump 13's z position
    long bad;         // the test's answer (from 2)
  };
  for (const Case& k : {Case{999.0, 50e-6, 2}, Case{3e3, 50e-6, 10}, Case{nan, 50e-6, 10}, Case{999.0, inf, 13},
                        Case{3e3, -inf, 13}, Case{0.0, nan, 13}}) {
    State s = octs;
    s.vel[10].x = k.v10;
    s.pos[13].z = k.z13;
    State ref = s;
    for (size_t c = 8; c < 16; c += 4) ASSERT_TRUE(second_half_plain_spheres(md, ref, c, c + 4));
    ASSERT_EQ(std::max(2L, scalar_bad(ref, 8, 16, vmax2)), k.bad);
    long bad = 2;
    ASSERT_TRUE(second_half_plain_sphere_oct(md, s, 8, vmax2, bad));
    EXPECT_EQ(bad, k.bad) << "v " << k.v10 << ", z " << k.z13;
  }
  // what it must decline, leaving the state as it was
  const State before = octs;
  long bad = -1;
  if (compound) {
    EXPECT_FALSE(first_half_plain_sphere_oct(md, octs, 16));  // a dimer among them
    EXPECT_FALSE(second_half_plain_sphere_oct(md, octs, 16, vmax2, bad));
  } else {
    EXPECT_TRUE(first_half_plain_sphere_oct(md, octs, 16));  // plain spheres all
    octs = before;
  }
  Model mb = md;
  mb.body_forces.push_back(body::make_body_force(body::body_force_names().front()));
  EXPECT_FALSE(first_half_plain_sphere_oct(mb, octs, 0));
  EXPECT_FALSE(second_half_plain_sphere_oct(mb, octs, 0, vmax2, bad));
  EXPECT_EQ(bad, -1);
  EXPECT_TRUE(same(before.vel, octs.vel) && same(before.pos, octs.pos) && same(before.sphere_pos, octs.sphere_pos) &&
              same(before.omega, octs.omega));
}

}  // namespace

TEST(PlainSpheresLanes, EightPlainSpheresGetTheBitsOfFourAtATime) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512 on this CPU: no eight lanes";
  plain_octs_case(true);
  plain_octs_case(false);
}
