// The force stage (engine/core/forces.cpp) conserves energy with elastic frictionless contacts:
// a gas of 1000 spheres (e = 1, mu = 0) in a box of planes in x and z, periodic in y, no gravity,
// keeps kinetic + rotational + elastic contact energy within 0.1 % over 1e5 steps. The elastic
// energy of a Hertz contact is (8/15) E* sqrt(R*) d^(5/2) (the integral of (4/3) E* sqrt(R*) d^1.5).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

constexpr double kR = 10e-6;

double energy(const World& w) {
  const Model& m = w.model();
  const State& s = w.state();
  const ClumpType& ty = m.types[0];
  const double Estar = m.pair(0, 0).Estar;
  double E = 0;
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    E += 0.5 * ty.mass * norm2(s.vel[c]);
    E += 0.5 * dot(s.omega[c], s.angmom[c]);
  }
  const double width = m.domain.width;
  const auto& nb = s.nb;
  for (size_t i = 0; i < s.n_spheres(); ++i) {
    for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
      const uint32_t j = nb.j[k];
      Vec3 d = s.sphere_pos[i] - s.sphere_pos[j];
      d.y -= width * std::nearbyint(d.y / width);
      const double ov = s.sphere_radius[i] + s.sphere_radius[j] - norm(d);
      if (ov > 0) {
        const double Rs = s.sphere_radius[i] * s.sphere_radius[j] /
                          (s.sphere_radius[i] + s.sphere_radius[j]);
        E += 8.0 / 15.0 * Estar * std::sqrt(Rs) * std::pow(ov, 2.5);
      }
    }
    for (const Plane& pl : m.planes) {
      const double ov = s.sphere_radius[i] - dot(s.sphere_pos[i] - pl.point, pl.normal);
      if (ov > 0) E += 8.0 / 15.0 * Estar * std::sqrt(s.sphere_radius[i]) * std::pow(ov, 2.5);
    }
  }
  return E;
}

TEST(Forces, ElasticFrictionlessGasOf1000SpheresKeepsTotalEnergyWithin0p1PercentOver1e5Steps) {
  Model m;
  Material mat;
  mat.restitution = 1.0;
  mat.friction = 0.0;
  m.materials.push_back(mat);
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, kR}});
  m.types.push_back(t);
  const int n = 10;
  const double a = 3 * kR, L = n * a;  // lattice spacing; box edge (solid fraction 0.155)
  m.domain.periodic_y = true;
  m.domain.width = L;
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});
  m.planes.push_back({{L, 0, 0}, {-1, 0, 0}, 0});
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.planes.push_back({{0, 0, L}, {0, 0, -1}, 0});
  m.stepping.gravity = {0, 0, 0};
  m.stepping.dt = 0.2 * rayleigh_time(kR, mat);
  World w(std::move(m));
  std::mt19937_64 rng(12345);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2 - 1; };  // [-1, 1)
  for (int ix = 0; ix < n; ++ix)
    for (int iy = 0; iy < n; ++iy)
      for (int iz = 0; iz < n; ++iz)
        w.add_clump(0, {(ix + 0.5) * a, (iy + 0.5) * a, (iz + 0.5) * a}, {},
                    Vec3{uni(), uni(), uni()} * 1.0);  // m/s
  w.prepare();
  const double E0 = energy(w);
  double worst = 0;
  const int steps = 100000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    w.step();
    if (k % 1000 == 999) worst = std::max(worst, std::abs(energy(w) / E0 - 1));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("elastic gas: %d steps of %zu spheres (dt %.3g s = 0.2 T_R, %lld list builds) in "
              "%.1f s; max relative energy error %.3e (tol 1e-3)\n",
              steps, w.state().n_spheres(), w.model().stepping.dt,
              static_cast<long long>(w.state().nb.builds), secs, worst);
  EXPECT_LT(worst, 1e-3);
}

}  // namespace

namespace {

// Total linear and angular momentum (about the origin) of all clumps.
std::pair<Vec3, Vec3> momenta(const World& w) {
  Vec3 P, L;
  const State& s = w.state();
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    const double m = w.model().types[static_cast<size_t>(s.clump_type[c])].mass;
    P += m * s.vel[c];
    L += m * cross(s.pos[c], s.vel[c]) + s.angmom[c];
  }
  return {P, L};
}

// Oblique, spinning impacts of two multi-sphere clumps with friction, damping, JKR and rolling
// resistance: contact forces act at one contact point on both clumps and rolling torques are
// equal and opposite, so linear and angular momentum are conserved (relative 1e-9); this checks
// the lever arms of the force stage and reduce_to_clumps, and the torque on j that the rows
// leave in the pair's slot for the gather (with the rolling models' -M: without it the angular
// momentum drifts by 0.1-0.2 of its scale, checked).
class ClumpImpact : public ::testing::TestWithParam<std::string> {};

TEST_P(ClumpImpact, ObliqueSpinningClumpImpactConservesLinearAndAngularMomentumWithin1e9) {
  Model m;
  Material mat;
  mat.gamma = 2.0;  // strong cohesion: the clumps stick, then roll and twist on each other
  mat.rolling_friction = 0.1;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", GetParam(), {}});
  ClumpType a, b;
  a.shape = make_clump_template({{{0, 0, 0}, 10e-6}, {{12e-6, 3e-6, 0}, 7e-6}, {{-3e-6, 9e-6, 2e-6}, 6e-6}});
  b.shape = make_clump_template({{{0, 0, 0}, 8e-6}, {{0, 0, 11e-6}, 8e-6}});
  m.types = {a, b};
  m.stepping.gravity = {0, 0, 0};
  m.stepping.dt = 1e-8;
  World w(std::move(m));
  w.add_clump(0, {0, 0, 0}, axis_angle(Vec3{0, 0.6, 0.8}, 0.7), {0.3, 0.05, 0}, {2e4, -1e4, 3e4});
  w.add_clump(1, {32e-6, 6e-6, 4e-6}, axis_angle(Vec3{1, 0, 0}, 1.1), {-0.3, 0, 0.02}, {0, 5e4, -2e4});
  w.prepare();
  const auto [P0, L0] = momenta(w);
  const double mv = w.model().types[0].mass * 0.3;  // momentum scale
  double worst_P = 0, worst_L = 0, contact_steps = 0;
  for (int k = 0; k < 4000; ++k) {
    w.step();
    for (uint8_t t : w.state().nb.touching) contact_steps += t;
    const auto [P, L] = momenta(w);
    worst_P = std::max(worst_P, norm(P - P0) / mv);
    worst_L = std::max(worst_L, norm(L - L0) / (mv * 30e-6));
  }
  std::printf("clump impact (%s rolling): %g contact-steps, momentum error %.2e, angular momentum "
              "error %.2e (tol 1e-9)\n",
              GetParam().c_str(), contact_steps, worst_P, worst_L);
  EXPECT_GT(contact_steps, 1000);  // a lasting (bonded) contact
  EXPECT_LT(worst_P, 1e-9);
  EXPECT_LT(worst_L, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Rolling, ClumpImpact, ::testing::Values("none", "cdt", "epsd"),
                         [](const auto& info) { return info.param; });

}  // namespace

namespace {

// The gather's view of the touching pairs (NeighbourList::rev_slot, per place of the transposed
// index): after every step, 1 + the slot of each touching entry and 0 for every other, through
// new contacts (slots handed out after the rows), contacts that let go, list rebuilds and a
// prepare (which restores the slots) in mid-run. Fails without the hand-out's fix-up, the
// rebuild's refill or the prepare's (the rows write only the entries that begin or stop
// touching; each checked).
TEST(Forces, TheGathersSlotIndexHoldsExactlyTheTouchingEntries) {
  auto w = test::small_packing(test::threaded_spec(11));  // settling: contacts made and lost
  const NeighbourList& nb = w->state().nb;
  size_t touching = 0, new_contacts = 0, let_go = 0;
  std::vector<uint8_t> before;
  for (int k = 0; k < 20000; ++k) {
    if (k == 7000) {
      w->invalidate();
      w->prepare();
    }
    before = nb.touching;
    const int64_t builds = nb.builds;
    w->step();
    ASSERT_EQ(nb.rev_slot.size(), nb.size());
    for (size_t q = 0; q < nb.size(); ++q) {
      const uint32_t e = nb.rev_k[q];
      ASSERT_EQ(nb.rev_of[e], q);
      const uint32_t want = nb.touching[e] ? nb.slots.of[e] : 0u;
      ASSERT_NE(nb.touching[e] ? nb.slots.of[e] : 1u, 0u) << "a touching entry without a slot";
      ASSERT_EQ(nb.rev_slot[q], want) << "step " << k << ", entry " << e;
      touching += nb.touching[e];
      new_contacts += nb.builds == builds && nb.touching[e] && !before[e];
      let_go += nb.builds == builds && !nb.touching[e] && before[e];
    }
  }
  std::printf("rev_slot: %zu touching entry-steps, %zu new contacts, %zu let go\n", touching, new_contacts, let_go);
  EXPECT_GT(touching, 100000u);
  EXPECT_GT(new_contacts, 1000u);
  EXPECT_GT(let_go, 1000u);
}

// A prepare whose evaluation finds a contact the state it restores has no slot for (a sphere
// moved onto another between steps) must not leave the gather a stale slot for it: moved back
// apart before the next step, the pair is far, holds no slot, and its place must read 0.
// (Without World::prepare's clearing of rev_slot it reads the slot of the prepare's contact;
// checked.)
TEST(Forces, APrepareLeavesTheGatherNoSlotOfAContactItDidNotKeep) {
  Model m;
  Material mat;
  mat.gamma = 1.4e-3;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, kR}});
  m.types.push_back(t);
  m.stepping.dt = 0.2 * rayleigh_time(kR, mat);
  World w(std::move(m));
  const double gap = 0.5 * 0.4 * kR;  // half the default skin: in the list, not touching
  w.add_clump(0, {0, 0, 0});
  w.add_clump(0, {2 * kR + gap, 0, 0});
  w.prepare();
  w.step();
  const NeighbourList& nb = w.state().nb;
  ASSERT_EQ(nb.size(), 1u);
  ASSERT_FALSE(nb.touching[0]);
  w.state().pos[1].x = 2 * kR - 1e-8;  // onto sphere 0 (a move below the skin: no rebuild)
  w.invalidate();
  w.prepare();
  EXPECT_EQ(nb.builds, 1);
  EXPECT_FALSE(nb.touching[0]);  // restored: the prepare does not advance the contacts
  w.state().pos[1].x = 2 * kR + gap;  // and back
  w.step();
  EXPECT_EQ(nb.builds, 1);
  EXPECT_FALSE(nb.touching[0]);
  EXPECT_EQ(nb.rev_slot[0], 0u);
  EXPECT_EQ(w.state().sphere_force[0].x, 0.0);  // beyond the JKR bond's reach: no force
}

}  // namespace
