// The sphere-sphere contacts four at a time in AVX2 lanes and eight in AVX-512 lanes
// (engine/contact/kernels_lanes.h, used by forces.cpp pair_rows_lanes) give the scalar path's
// bits: pair_geom + evaluate_fast of the JKR law, contact by contact, and a settling packing
// stepped with and without the lanes.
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

// One lane's result.
struct LaneResult {
  Vec3 F, torque_i, torque_j, tangential;
  double sqrt_a = 0;
  bool ok = false;
};

// N cases as pair_rows_lanes hands its near entries to the lanes (kernels_lanes.h run_groups).
struct CaseLanes {
  const Case* c;
  size_t n;
  const contact::PairParams& p;
  double step;
  LaneResult* r;
  size_t q0 = 0;
  size_t size() const { return n; }
  double dt() const { return step; }
  void group(size_t first, int, int) { q0 = first; }
  const Case& k(int l) const { return c[q0 + static_cast<size_t>(l)]; }
  const Vec3& d(int l) const { return k(l).d; }
  double dist2(int l) const { return k(l).dist2; }
  double ri(int l) const { return k(l).a.radius; }
  double rj(int l) const { return k(l).b.radius; }
  const Vec3& vel_i(int l) const { return k(l).a.vel; }
  const Vec3& omega_i(int l) const { return k(l).a.omega; }
  const Vec3& off_i(int l) const { return k(l).a.offset; }
  const Vec3& vel_j(int l) const { return k(l).b.vel; }
  const Vec3& omega_j(int l) const { return k(l).b.omega; }
  const Vec3& off_j(int l) const { return k(l).b.offset; }
  double mass_i(int l) const { return k(l).a.mass; }
  double mass_j(int l) const { return k(l).b.mass; }
  const contact::PairParams& params(int) const { return p; }
  const contact::History& hist(int l) const { return k(l).h; }
  bool eligible(int l) const { return (k(l).h.bonded & 1u) != 0; }
  template <class Out>
  void result(int l, const Out& out) {
    LaneResult& x = r[q0 + static_cast<size_t>(l)];
    x.F = contact::lanes::lane<Vec3>(out.F, l);
    x.torque_i = contact::lanes::lane<Vec3>(out.torque_i, l);
    x.torque_j = contact::lanes::lane<Vec3>(out.torque_j, l);
    x.tangential = contact::lanes::lane<Vec3>(out.tangential, l);
    x.sqrt_a = out.sqrt_a[l];
    x.ok = out.ok[l] != 0;
  }
};

// compiled for each width's target, as forces.cpp's rows_avx2 / rows_avx512
__attribute__((target(SPREADLAB_TARGET_AVX2))) void run_lanes4(CaseLanes& src) {
  contact::lanes::avx2::run_groups<contact::lanes::V4>(src);
}
__attribute__((target(SPREADLAB_TARGET_AVX512))) void run_lanes8(CaseLanes& src) {
  contact::lanes::avx512::run_groups<contact::lanes::V8>(src);
}
void run_lanes(int width, const Case* c, const contact::PairParams& p, double dt, LaneResult* r) {
  CaseLanes src{c, static_cast<size_t>(width), p, dt, r};
  if (width == 8) run_lanes8(src);
  else run_lanes4(src);
}

// Random bonded contacts (overlaps from 1.3 times the critical overlap, where the bond breaks,
// to 40 nm, some at exactly 0 and some within 1e-7 of the critical one), velocities and spins
// from rest to 1 m/s (so that Newton takes from 0 to many steps after its warm start), offsets
// of multi-sphere clumps, tangential springs from clear to far past the Coulomb limit
// (sliding), warm starts from the last step's root and from poor guesses, and unbonded lanes,
// in groups of `width` lanes. Every lane the kernel takes must give pair_geom + evaluate_fast's
// force, torques on i and on j (forces.cpp near_entry's), spring and float root bit for bit;
// the lanes it declines must be those the scalar path handles differently (a stretched bond at
// or near its break, no warm start, no bond), and it must take the stretched bonds that hold.
void check_lanes_against_the_scalar_law(int width) {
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
  ASSERT_LT(p.jkr_break3, 0);
  int taken = 0, declined = 0, slid = 0, newton_long = 0, stretched = 0, broken = 0;
  const int groups = 80000 / width;  // 80,000 contacts at either width
  for (int group = 0; group < groups; ++group) {
    Case c[8];
    for (int l = 0; l < width; ++l) {
      Case& k = c[l];
      k.a.radius = 10e-6 + 12e-6 * (uni() + 0.5);
      k.b.radius = 10e-6 + 12e-6 * (uni() + 0.5);
      const int kind = static_cast<int>(rng() % 16);
      const double Rstar = k.a.radius * k.b.radius / (k.a.radius + k.b.radius);
      const double dc = contact::jkr::critical_overlap(Rstar, p.gamma, p.Estar);  // < 0
      const double overlap = kind == 0    ? 1.3 * dc * (uni() + 0.5)
                             : kind == 9  ? dc * (1 + 1e-7 * uni())  // at the break, either side
                             : kind == 1  ? 0.0
                                          : 4e-8 * (uni() + 0.5);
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
    LaneResult out[8];
    run_lanes(width, c, p, dt, out);
    for (int l = 0; l < width; ++l) {
      const Case& k = c[l];
      Vec3 li, lj;
      const contact::Geom g = pair_geom(k.d, k.dist2, k.a, k.b, dt, li, lj);
      contact::History h = k.h;
      Vec3 F, M;
      const bool act = contact::evaluate_fast<contact::FastKind::JkrViscoMindlin>(p, g, h, F, M);
      if (!out[l].ok) {
        ++declined;
        // declined only where the scalar path takes another branch than the lanes' one
        const double s0 = k.h.aux, p3 = s0 * s0 * s0, inv_R = 1.0 / g.Rstar;
        const double dg = 4.0 * p3 * inv_R - p.jkr_c, s1 = s0 - (p3 * s0 * inv_R - p.jkr_c * s0 - g.overlap) / dg;
        const bool cold = !(s0 > 0 && dg > 0 && s1 > 0.5 * s0 && s1 < 2.0 * s0);  // jkr.h's warm start rejected
        const double dc = contact::jkr::critical_overlap(g.Rstar, p.gamma, p.Estar);
        const bool near_break = g.overlap < 0 && g.overlap <= dc * (1 - 1e-6);  // (1e-6 of the cube: 3.3e-7 of d)
        broken += g.overlap < dc;
        const bool other = near_break || !(k.h.bonded & 1u) || cold;
        EXPECT_TRUE(other) << "group " << group << " lane " << l << " declined at overlap " << g.overlap;
        continue;
      }
      ++taken;
      stretched += g.overlap < 0;
      ASSERT_TRUE(act);
      const Vec3 &Fl = out[l].F, &Tl = out[l].torque_i, &tl = out[l].tangential, &Tjl = out[l].torque_j;
      const Vec3 T = cross(li, F) + M, Tj = cross(lj, -F) - M;
      ASSERT_TRUE(same_bits(F, Fl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(T, Tl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(Tj, Tjl)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(h.tangential, tl)) << "group " << group << " lane " << l;
      const float aux = static_cast<float>(out[l].sqrt_a);
      ASSERT_TRUE(same_bits(h.aux, aux)) << "group " << group << " lane " << l;
      contact::History h0 = k.h;
      const double fmax = p.mu * contact::kernels::jkr_normal_inline(p, g, h0).fn_friction;
      slid += norm(F - dot(F, g.n) * g.n) >= fmax * (1 - 1e-12);
      newton_long += std::abs(static_cast<double>(k.h.aux) - out[l].sqrt_a) > 1e-6 * out[l].sqrt_a;
    }
  }
  std::printf("%d lanes: taken %d (stretched bonds %d), declined %d (broken bonds %d); sliding %d, far warm starts %d\n",
              width, taken, stretched, declined, broken, slid, newton_long);
  EXPECT_GT(taken, 50000);
  EXPECT_GT(declined, 10000);
  EXPECT_GT(slid, 1000);
  EXPECT_GT(newton_long, 1000);
  EXPECT_GT(stretched, 2000);
  EXPECT_GT(broken, 500);
}
}  // namespace

TEST(PairLanes, FourContactsInLanesGetTheBitsOfTheScalarLaw) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the lanes are not used";
  check_lanes_against_the_scalar_law(4);
}

TEST(PairLanes, EightContactsInLanesGetTheBitsOfTheScalarLaw) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512 on this CPU: the eight lanes are not used";
  check_lanes_against_the_scalar_law(8);
}

namespace {
uint64_t settle(int lane_width, bool clumps, int steps) {
  test::PackingSpec spec;
  spec.seed = 23;
  spec.spacing = 24e-6;
  spec.layers = 5;
  spec.shapes = {{{{0, 0, 0}, 9e-6}}, {{{0, 0, 0}, 11e-6}}};
  if (clumps) spec.shapes.push_back({{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}});
  spec.contact_lane_width = lane_width;
  const std::unique_ptr<World> packing = test::small_packing(spec);
  World& w = *packing;
  w.run(steps);
  return state_hash(w.state());
}
}  // namespace

// A settling JKR packing (spheres; spheres and dimers) stepped 2,000 steps in eight lanes (where
// the CPU has AVX-512), in four and one contact at a time: the same state hash.
TEST(PairLanes, ASettlingPackingHasTheSameHashWithAndWithoutTheLanes) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the lanes are not used";
  for (const bool clumps : {false, true}) {
    const uint64_t one = settle(0, clumps, 2000);
    EXPECT_EQ(settle(4, clumps, 2000), one) << "clumps " << clumps;
    if (cpu_has_avx512()) {
      EXPECT_EQ(settle(8, clumps, 2000), one) << "clumps " << clumps;
    }
  }
}
