// The sphere-sphere contacts four at a time in AVX2 lanes (engine/contact/kernels_lanes.h, used by
// forces.cpp pair_rows_lanes) give the scalar path's bits: pair_geom + evaluate_fast of the
// JKR law, contact by contact, and a settling packing stepped with and without the lanes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "engine/contact/evaluate.h"
#include "engine/contact/kernels_lanes.h"
#include "engine/core/hash.h"
#include "engine/core/integrate.h"
#include "engine/core/model.h"
#include "engine/core/pair_geom.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// One random contact: two spheres' sides, their centre difference, and a history.
struct Case {
  Vec3 d;
  double dist2 = 0;
  PairSide a, b;
  contact::History h;
};

// The lanes of four cases (as pair_rows_lanes fills them).
__attribute__((target("avx2"))) contact::lanes::PairLanesOut run_lanes(const Case* c, const contact::PairParams& p,
                                                                      double dt) {
  using namespace contact::lanes;
  PairLanesIn in;
  in.d = gather4x3([&](int l) { return c[l].d; });
  in.dist2 = gather4([&](int l) { return c[l].dist2; });
  in.ri = gather4([&](int l) { return c[l].a.radius; });
  in.rj = gather4([&](int l) { return c[l].b.radius; });
  in.vel_i = gather4x3([&](int l) { return c[l].a.vel; });
  in.omega_i = gather4x3([&](int l) { return c[l].a.omega; });
  in.off_i = gather4x3([&](int l) { return c[l].a.offset; });
  in.vel_j = gather4x3([&](int l) { return c[l].b.vel; });
  in.omega_j = gather4x3([&](int l) { return c[l].b.omega; });
  in.off_j = gather4x3([&](int l) { return c[l].b.offset; });
  in.mass_i = gather4([&](int l) { return c[l].a.mass; });
  in.mass_j = gather4([&](int l) { return c[l].b.mass; });
  in.Estar = bcast(p.Estar);
  in.Gstar = bcast(p.Gstar);
  in.beta = bcast(p.beta);
  in.mu = bcast(p.mu);
  in.gamma = bcast(p.gamma);
  in.jkr_c = bcast(p.jkr_c);
  in.jkr_k = bcast(p.jkr_k);
  in.tangential = gather4x3([&](int l) { return c[l].h.tangential; });
  in.aux = gather4([&](int l) { return static_cast<double>(c[l].h.aux); });
  for (int l = 0; l < 4; ++l) in.ok[l] = (c[l].h.bonded & 1u) ? -1 : 0;
  in.dt = dt;
  PairLanesOut out;
  jkr_visco_mindlin4(in, out);
  return out;
}

}  // namespace

// Random bonded contacts (overlaps from -2 to 40 nm, some at exactly 0), velocities and spins
// from rest to 1 m/s (so that Newton takes from 0 to many steps after its warm start), offsets
// of multi-sphere clumps, tangential springs from clear to far past the Coulomb limit
// (sliding), warm starts from the last step's root and from poor guesses, and unbonded lanes.
// Every lane the kernel takes must give pair_geom + evaluate_fast's force, torques on i and on
// j (forces.cpp near_entry's), spring and float root bit for bit; the lanes it declines must be those the scalar path
// handles differently (negative overlap, no warm start, no bond).
TEST(PairLanes, FourContactsInLanesGetTheBitsOfTheScalarLaw) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the lanes are not used";
  Material mat;
  mat.gamma = 1.4e-3;
  mat.friction = 0.5;
  Model m;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, 10e-6}});
  m.types.push_back(t);
  m.finalize();
  const contact::PairParams& p = m.pair(0, 0);
  ASSERT_GT(p.jkr_c, 0);
  const double dt = 1e-8;
  std::mt19937_64 rng(17);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };  // [-0.5, 0.5)
  int taken = 0, declined = 0, slid = 0, newton_long = 0;
  for (int group = 0; group < 20000; ++group) {
    Case c[4];
    for (int l = 0; l < 4; ++l) {
      Case& k = c[l];
      k.a.radius = 10e-6 + 12e-6 * (uni() + 0.5);
      k.b.radius = 10e-6 + 12e-6 * (uni() + 0.5);
      const int kind = static_cast<int>(rng() % 16);
      const double overlap = kind == 0 ? -2e-9 * (uni() + 0.5) : kind == 1 ? 0.0 : 4e-8 * (uni() + 0.5);
      const Vec3 dir{uni(), uni(), uni() + 0.7};
      const Vec3 n = (1.0 / norm(dir)) * dir;
      k.d = (k.a.radius + k.b.radius - overlap) * n;
      k.dist2 = norm2(k.d);
      const double speed = kind == 2 ? 0.0 : std::pow(10.0, -6 + 6 * (uni() + 0.5));
      k.a.vel = {speed * uni(), speed * uni(), speed * uni()};
      k.b.vel = {speed * uni(), speed * uni(), speed * uni()};
      k.a.omega = {1e4 * uni(), 1e4 * uni(), 1e4 * uni()};
      k.b.omega = {1e4 * uni(), 1e4 * uni(), 1e4 * uni()};
      if (kind % 3 == 0) k.a.offset = {8e-6 * uni(), 8e-6 * uni(), 8e-6 * uni()};  // a clump's sphere
      k.a.mass = 1e-10 * (1 + uni());
      k.b.mass = 1e-10 * (1 + uni());
      k.h.bonded = kind == 3 ? 0u : 1u;
      // the spring: clear, moderate, or far beyond the limit (it slides)
      const double spring = kind == 4 ? 0.0 : kind == 5 ? 1e-6 : 1e-9;
      k.h.tangential = {spring * uni(), spring * uni(), spring * uni()};
      // the warm start: the root at a nearby overlap (as last step), a poor guess, or none
      Vec3 li, lj;
      contact::Geom g = pair_geom(k.d, k.dist2, k.a, k.b, dt, li, lj);
      const double prev_overlap = g.overlap * (1 + (kind == 6 ? 0.3 : 1e-4) * uni());
      const double cj = p.jkr_c;
      const double s_prev = contact::jkr::sqrt_contact_radius_warm(prev_overlap, g.Rstar, cj, 0.0);
      k.h.aux = kind == 7 ? 0.0f : kind == 8 ? static_cast<float>(3 * s_prev) : static_cast<float>(s_prev);
    }
    const contact::lanes::PairLanesOut out = run_lanes(c, p, dt);
    for (int l = 0; l < 4; ++l) {
      const Case& k = c[l];
      Vec3 li, lj;
      const contact::Geom g = pair_geom(k.d, k.dist2, k.a, k.b, dt, li, lj);
      contact::History h = k.h;
      Vec3 F, M;
      const bool act = contact::evaluate_fast<contact::FastKind::JkrViscoMindlin>(p, g, h, F, M);
      if (!out.ok[l]) {
        ++declined;
        // declined only where the scalar path takes another branch than the lanes' one
        const double s0 = k.h.aux, p3 = s0 * s0 * s0, inv_R = 1.0 / g.Rstar;
        const double dg = 4.0 * p3 * inv_R - p.jkr_c, s1 = s0 - (p3 * s0 * inv_R - p.jkr_c * s0 - g.overlap) / dg;
        const bool cold = !(s0 > 0 && dg > 0 && s1 > 0.5 * s0 && s1 < 2.0 * s0);  // jkr.h's warm start rejected
        const bool other = g.overlap < 0 || !(k.h.bonded & 1u) || cold;
        EXPECT_TRUE(other) << "group " << group << " lane " << l << " declined at overlap " << g.overlap;
        continue;
      }
      ++taken;
      ASSERT_TRUE(act);
      const Vec3 Fl{out.F.x[l], out.F.y[l], out.F.z[l]};
      const Vec3 Tl{out.torque_i.x[l], out.torque_i.y[l], out.torque_i.z[l]};
      const Vec3 tl{out.tangential.x[l], out.tangential.y[l], out.tangential.z[l]};
      const Vec3 Tjl{out.torque_j.x[l], out.torque_j.y[l], out.torque_j.z[l]};
      const Vec3 T = cross(li, F) + M, Tj = cross(lj, -F) - M;
      ASSERT_TRUE(same_bits(F, Fl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(T, Tl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(Tj, Tjl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(h.tangential, tl)) << "group " << group << " lane " << l;
      const float aux = static_cast<float>(out.sqrt_a[l]);
      ASSERT_TRUE(same_bits(h.aux, aux)) << "group " << group << " lane " << l;
      contact::History h0 = k.h;
      const double fmax = p.mu * contact::kernels::jkr_normal_inline(p, g, h0).fn_friction;
      slid += norm(F - dot(F, g.n) * g.n) >= fmax * (1 - 1e-12);
      newton_long += std::abs(static_cast<double>(k.h.aux) - out.sqrt_a[l]) > 1e-6 * out.sqrt_a[l];
    }
  }
  std::printf("lanes taken %d, declined %d; sliding %d, far warm starts %d\n", taken, declined, slid, newton_long);
  EXPECT_GT(taken, 50000);
  EXPECT_GT(declined, 10000);
  EXPECT_GT(slid, 1000);
  EXPECT_GT(newton_long, 1000);
}

namespace {
uint64_t settle(bool lanes, bool clumps, int steps) {
  test::PackingSpec spec;
  spec.seed = 23;
  spec.spacing = 24e-6;
  spec.layers = 5;
  spec.shapes = {{{{0, 0, 0}, 9e-6}}, {{{0, 0, 0}, 11e-6}}};
  if (clumps) spec.shapes.push_back({{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}});
  spec.contact_lanes = lanes;
  const std::unique_ptr<World> packing = test::small_packing(spec);
  World& w = *packing;
  w.run(steps);
  return state_hash(w.state());
}
}  // namespace

// A settling JKR packing (spheres; spheres and dimers) stepped 2,000 steps with the lanes and
// one contact at a time: the same state hash.
TEST(PairLanes, ASettlingPackingHasTheSameHashWithAndWithoutTheLanes) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the lanes are not used";
  EXPECT_EQ(settle(true, false, 2000), settle(false, false, 2000));
  EXPECT_EQ(settle(true, true, 2000), settle(false, true, 2000));
}
