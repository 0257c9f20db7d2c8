// Performance paths (docs/performance.md) give the same physics: the threaded step of a small
// packing (parallel_min_spheres = 0, so 2 threads really split it) has the same state hash as
// 1 thread; the warm-started JKR inversion finds the cold start's root; the devirtualised law
// path gives the function-pointer path's bits; the minimum image's shortcuts give the general
// formula's bits.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <tuple>

#include "engine/contact/evaluate.h"
#include "engine/contact/jkr.h"
#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/neighbours.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

namespace {

uint64_t settle(int threads, int steps, bool rolling) {
  omp_set_num_threads(threads);
  test::PackingSpec spec = test::threaded_spec(11);
  spec.rolling = rolling;
  const std::unique_ptr<World> packing = test::small_packing(spec);
  World& w = *packing;
  w.run(steps);
  omp_set_num_threads(1);
  return state_hash(w.state());
}

}  // namespace

TEST(PerformancePaths, ThreadedStepOfASmallPackingHasTheSameHashFor1And2Threads) {
  EXPECT_EQ(settle(1, 1500, false), settle(2, 1500, false));
  EXPECT_EQ(settle(1, 600, true), settle(2, 600, true));  // generic (function-pointer) path
}

// The root of s^4/R - c s - d polished in long double (Newton from the double root until the
// step stops changing it): the reference for the double inversions' accuracy.
long double polished_root(double d, double R, double c, double s0) {
  long double s = s0;
  for (int it = 0; it < 20; ++it) {
    const long double g = s * s * s * s / R - c * s - d, dg = 4 * s * s * s / R - c;
    s -= g / dg;
  }
  return s;
}

TEST(PerformancePaths, WarmAndColdJkrRadiiAreTheRootTo1e13) {
  const double R = 9e-6, gamma = 1.4e-3, E = 1.15e9;
  const double c = contact::jkr::c_coeff(gamma, E);
  const double dc = contact::jkr::critical_overlap(R, gamma, E);
  std::mt19937_64 rng(3);
  double s_prev = 0, worst_warm = 0, worst_cold = 0;
  for (int k = 0; k < 20000; ++k) {
    // a slow random walk of the overlap, with occasional jumps (poor guesses), and every 101st
    // step near the critical overlap (where g' -> 0 and Newton converges slowest)
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    static double d = 0;
    d = (k % 997 == 0) ? dc + u * (5e-8 - dc) : std::clamp(d + (u - 0.5) * 2e-11, dc, 5e-8);
    const double dk = (k % 101 == 0) ? dc * (1 - 1e-3 * u) : d;
    const double cold = contact::jkr::contact_radius(dk, R, gamma, E);
    const double s = contact::jkr::sqrt_contact_radius_warm(dk, R, c, static_cast<float>(s_prev));
    const long double ref = polished_root(dk, R, c, s);
    const long double a_ref = ref * ref;
    worst_warm = std::max(worst_warm, static_cast<double>(std::abs(s * s - a_ref) / a_ref));
    worst_cold = std::max(worst_cold, static_cast<double>(std::abs(cold - a_ref) / a_ref));
    if (dk == d) s_prev = s;
  }
  std::printf("worst relative error of the contact radius: warm %.2e, cold %.2e (tol 1e-13)\n", worst_warm,
              worst_cold);
  EXPECT_LT(worst_warm, 1e-13);
  EXPECT_LT(worst_cold, 1e-13);
}

TEST(PerformancePaths, DevirtualisedLawGivesTheFunctionPointerPathsBits) {
  for (const char* normal : {"hertz", "jkr"}) {
    const contact::Law law = contact::make_law({normal, "viscoelastic_e", "mindlin", "none", {}});
    ASSERT_NE(contact::fast_kind(law), contact::FastKind::Generic);
    Material mat;
    mat.gamma = 1.4e-3;
    contact::PairParams p = make_pair_params(mat, mat);
    std::mt19937_64 rng(5);
    auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };
    contact::History h1, h2;
    for (int k = 0; k < 5000; ++k) {
      contact::Geom g;
      const Vec3 nv{uni(), uni(), uni() + 1.0};
      g.n = (1.0 / norm(nv)) * nv;
      g.overlap = (k % 100 < 90) ? 2e-8 * (uni() + 0.45) : -1e-6;
      g.Rstar = 8e-6;
      g.mstar = 1e-10;
      g.vn = 1e-2 * uni();
      const Vec3 v{1e-2 * uni(), 1e-2 * uni(), 1e-2 * uni()};
      g.vt = v - dot(v, g.n) * g.n;
      g.dt = 1e-8;
      Vec3 F1, M1, F2, M2;
      const bool a1 = contact::evaluate(law, p, g, g.Rstar, h1, F1, M1);
      const bool a2 = std::string(normal) == "jkr"
                          ? contact::evaluate_fast<contact::FastKind::JkrViscoMindlin>(p, g, h2, F2, M2)
                          : contact::evaluate_fast<contact::FastKind::HertzViscoMindlin>(p, g, h2, F2, M2);
      ASSERT_EQ(a1, a2);
      if (a1) {
        ASSERT_EQ(0, std::memcmp(&F1, &F2, sizeof F1)) << normal << " step " << k;
      }
      ASSERT_EQ(0, std::memcmp(&h1, &h2, sizeof h1)) << normal << " step " << k;
    }
  }
}

// min_image's shortcuts (|dy| <= w/4, w * 3/4 <= |dy| <= w * 5/4) against the general formula
// dy - w nearbyint(dy / w), bit for bit: random differences over (-2w, 2w), the shortcut
// margins and their neighbours one ulp away, and both zeros (-0 becomes +0 in both).
TEST(PerformancePaths, MinImageShortcutsKeepTheFormulasBits) {
  auto general = [](double dy, double w) { return dy - w * std::nearbyint(dy / w); };
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int checked = 0;
  for (const double w : {1.0, 0.3e-3, 1.7e-4, 3.0}) {
    std::vector<double> dys = {0.0, -0.0, w, -w, 0.5 * w, -0.5 * w, 1.5 * w, -1.5 * w};
    for (const double f : {0.25, 0.75, 1.25, 0.5, 1.5}) {
      for (const double sgn : {1.0, -1.0}) {
        const double m = sgn * f * w;
        dys.push_back(m);
        dys.push_back(std::nextafter(m, 0.0));
        dys.push_back(std::nextafter(m, sgn * 10 * w));
      }
    }
    for (int k = 0; k < 20000; ++k) dys.push_back(u(rng) * w);
    for (const double dy : dys) {
      ASSERT_TRUE(same(min_image(dy, w), general(dy, w))) << "dy " << dy << " w " << w;
      ++checked;
    }
  }
  EXPECT_TRUE(same(min_image(-0.0, 1.0), 0.0));  // the subtraction's +0, kept
  EXPECT_EQ(min_image(0.7, 0.0), 0.7);           // not periodic: unchanged
  EXPECT_GT(checked, 80000);
}

// A lone sphere (a one-sphere clump whose centre is +0) skips its rotated offset, its lever arm
// and its orientation (forces.cpp contact_load, integrate.cpp): the positions, velocities,
// angular momenta, spins and sphere forces of a settling packing of spheres are those of the
// general clump path bit for bit after 800 steps; only the orientation differs: the lone
// spheres keep the one they were inserted with, the general path turns it.
TEST(PerformancePaths, LoneSpheresKeepEveryBitButTheirOrientation) {
  auto run = [](bool general) {
    test::PackingSpec spec;
    spec.seed = 17;
    spec.spacing = 19.5e-6;  // neighbours start 0.5-3.5 um apart
    spec.layers = 4;
    spec.shapes = {{{{0, 0, 0}, 9e-6}}, {{{0, 0, 0}, 8e-6}}, {{{0, 0, 0}, 9.5e-6}}};
    spec.general_sphere_path = general;
    std::unique_ptr<World> w = test::small_packing(spec);
    const std::vector<Quat> q0 = w->state().quat;
    size_t touching = 0;  // touching pairs summed over a sample every 100 steps
    for (int k = 0; k < 30; ++k) {
      w->run(100);
      for (uint8_t t : w->state().nb.touching) touching += t;
    }
    return std::make_tuple(std::move(w), q0, touching);
  };
  auto [fast, q_fast0, touching] = run(false);
  auto [general, q_general0, touching_general] = run(true);
  const State& a = fast->state();
  const State& b = general->state();
  ASSERT_TRUE(fast->model().types[0].lone_at_origin);
  ASSERT_FALSE(general->model().types[0].lone_at_origin);
  ASSERT_EQ(a.n_clumps(), b.n_clumps());
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  EXPECT_TRUE(same(a.pos, b.pos));
  EXPECT_TRUE(same(a.vel, b.vel));
  EXPECT_TRUE(same(a.angmom, b.angmom));
  EXPECT_TRUE(same(a.omega, b.omega));
  EXPECT_TRUE(same(a.sphere_force, b.sphere_force));
  EXPECT_TRUE(same(a.sphere_torque, b.sphere_torque));
  EXPECT_TRUE(same(a.quat, q_fast0));       // not integrated
  EXPECT_FALSE(same(b.quat, q_general0));   // turned (the spheres spin)
  std::printf("lone spheres: %zu spheres, %zu touching pairs summed over 30 samples\n", a.n_spheres(), touching);
  EXPECT_EQ(touching, touching_general);
  EXPECT_GT(touching, 200u);  // the spheres collide and stick: the check has teeth
}
