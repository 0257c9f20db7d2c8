// JKR cohesion (physics.md section 4) against theory, derived here independently of
// engine/contact/jkr.h:
//   F(a) = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^(3/2),  d(a) = a^2/R* - sqrt(4 pi gamma a/E*)
// - pull-off (largest tensile force, dF/da = 0): F_c = 3 pi gamma R*;
// - break under displacement control where dd/da = 0: a_c^3 = pi gamma R*^2 / (4 E*),
//   d_c = -(3/4) (pi^2 w^2 R* / E*^2)^(1/3) with w = 2 gamma (the force there is -5/9 F_c);
// - the bond forms on touch (d = 0, a jumps to a_0 = (sqrt(4 pi gamma/E*) R*)^(2/3), F = -8/9 F_c);
// - elastic impacts (e = 1) stick below v_s with (1/2) m* v_s^2 = W, the work of separation
//   W = integral of the tensile force from d_c to 0 (Thornton & Ning 1998's energy balance),
//   computed here by quadrature; closed form W = 0.5354 (F_c^5 / (E*^2 R*))^(1/3).
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "engine/contact/jkr.h"
#include "engine/core/forces.h"
#include "engine/core/integrate.h"
#include "engine/core/neighbours.h"
#include "tests/contact/impact.h"

using namespace spreadlab;
using namespace spreadlab::testing;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kR = 10e-6;  // m

Material sticky(double e = 1.0) {
  Material mat;
  mat.restitution = e;
  mat.friction = 0.5;
  mat.gamma = 1.4e-3;  // J/m^2, the paper's scaled value
  return mat;
}
double estar(const Material& a) { return 1.0 / (2 * (1 - a.nu * a.nu) / a.E); }

// --- the JKR curve, written out independently of jkr.h ---
struct Curve {
  double R, gamma, E;
  double c() const { return std::sqrt(4 * kPi * gamma / E); }
  double d(double a) const { return a * a / R - c() * std::sqrt(a); }
  double dd_da(double a) const { return 2 * a / R - 0.5 * c() / std::sqrt(a); }
  double F(double a) const {
    return 4 * E * a * a * a / (3 * R) - 4 * std::sqrt(kPi * gamma * E) * std::pow(a, 1.5);
  }
  double Fc() const { return 3 * kPi * gamma * R; }
  double a0() const { return std::pow(c() * R, 2.0 / 3.0); }  // d(a0) = 0
};

// a_c: root of dd/da = 0 (bisection; dd/da < 0 below, > 0 above).
double critical_a(const Curve& cv) {
  double lo = 1e-9 * cv.a0(), hi = cv.a0();
  for (int it = 0; it < 200; ++it) (cv.dd_da(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

// Golden-section minimum of f on [lo, hi] (unimodal).
double argmin(const std::function<double(double)>& f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  for (int it = 0; it < 200; ++it) {
    if (f(x1) < f(x2)) {
      hi = x2;
      x2 = x1;
      x1 = hi - g * (hi - lo);
    } else {
      lo = x1;
      x1 = x2;
      x2 = lo + g * (hi - lo);
    }
  }
  return 0.5 * (lo + hi);
}

// Work of separation: integral of -F dd from d_c to 0 along the stable branch, in a (midpoint).
double work_of_separation(const Curve& cv) {
  const double ac = critical_a(cv);
  const int n = 200000;
  const double h = (cv.a0() - ac) / n;
  double W = 0;
  for (int i = 0; i < n; ++i) {
    const double a = ac + (i + 0.5) * h;
    W += -cv.F(a) * cv.dd_da(a) * h;
  }
  return W;
}

TEST(JkrTheory, CriticalOverlapMatchesIndependentDerivationWithin1e9) {
  for (double R : {5e-6, 1e-5, 4e-5}) {
    const Curve cv{R, 1.4e-3, 1.15e9};
    // minimum of d(a) found numerically (golden section) and from dd/da = 0 (bisection)
    const double d_num = cv.d(argmin([&](double a) { return cv.d(a); }, 1e-6 * cv.a0(), cv.a0()));
    const double a_min = critical_a(cv);
    EXPECT_NEAR(cv.d(a_min) / d_num, 1.0, 1e-12);
    const double w = 2 * cv.gamma;
    const double d_closed = -0.75 * std::cbrt(kPi * kPi * w * w * R / (cv.E * cv.E));
    EXPECT_NEAR(d_num / d_closed, 1.0, 1e-9);
    EXPECT_NEAR(contact::jkr::critical_overlap(R, cv.gamma, cv.E) / d_closed, 1.0, 1e-9);
    EXPECT_NEAR(contact::jkr::critical_radius(R, cv.gamma, cv.E) / a_min, 1.0, 1e-6);
    // force at break: -5/9 of the pull-off force
    EXPECT_NEAR(cv.F(a_min) / cv.Fc(), -5.0 / 9.0, 1e-9);
  }
}

TEST(JkrTheory, WorkOfSeparationQuadratureMatchesClosedFormWithin0p1Percent) {
  const Curve cv{kR, 1.4e-3, 1.15e9};
  const double W = work_of_separation(cv);
  const double closed = 0.5354 * std::cbrt(std::pow(cv.Fc(), 5) / (cv.E * cv.E * cv.R));
  EXPECT_NEAR(W / closed, 1.0, 1e-3);
}

// The kernel along a slow displacement path: approach from apart, load, unload until the bond
// breaks. The tensile maximum is the pull-off force (2 %), the bond forms at d = 0 with
// F = -8/9 F_c and breaks within one path step of d_c; on the way the force is the analytic one.
TEST(JkrKernel, SlowDisplacementPathPullOffForceWithin2PercentAndBreakAtCriticalOverlap) {
  const Material mat = sticky();
  const contact::PairParams p = make_pair_params(mat, mat);
  const contact::Law law = contact::make_law({"jkr", "none", "none", "none", {}});
  const Curve cv{0.5 * kR, mat.gamma, p.Estar};
  const double dc = cv.d(critical_a(cv));
  const int n = 20003;  // path points do not fall on d_c exactly
  const double dlo = 2 * dc, dhi = -3 * dc, step = (dhi - dlo) / n;
  contact::History h;
  contact::Geom g;
  g.Rstar = cv.R;
  g.n = {0, 0, 1};
  g.dt = 1e-9;
  double first_touch = 1e9, max_tensile = 0, last_bonded = 1e9, first_free = -1e9;
  double worst_curve_err = 0;
  for (int i = 0; i <= 2 * n; ++i) {
    g.overlap = i <= n ? dlo + i * step : dhi - (i - n) * step;
    const contact::Normal nm = law.normal(p, g, h);
    if (i <= n) {
      if (nm.active && first_touch > 1e8) {
        first_touch = g.overlap;
        EXPECT_NEAR(nm.fn / cv.Fc(), -8.0 / 9.0, 2e-3) << "force at touch";
      }
      continue;
    }
    if (nm.active) {
      max_tensile = std::max(max_tensile, -nm.fn);
      last_bonded = g.overlap;
      // analytic force at this overlap: invert d(a) by bisection on the stable branch
      const double ac = contact::jkr::critical_radius(cv.R, cv.gamma, cv.E);
      double lo = ac, hi = 10 * cv.a0();
      for (int it = 0; it < 200; ++it) (cv.d(0.5 * (lo + hi)) < g.overlap ? lo : hi) = 0.5 * (lo + hi);
      worst_curve_err = std::max(worst_curve_err, std::abs(nm.fn - cv.F(lo)) / cv.Fc());
    } else if (first_free < -1e8) {
      first_free = g.overlap;
    }
  }
  const double err = max_tensile / cv.Fc() - 1;
  std::printf("JKR kernel: max tensile %.6g N vs 3 pi gamma R* %.6g N (err %.4f %%, tol 2 %%); "
              "break between d = %.6g and %.6g m, d_c = %.6g m\n",
              max_tensile, cv.Fc(), 100 * err, last_bonded, first_free, dc);
  EXPECT_LT(std::abs(err), 0.02);
  EXPECT_GT(first_touch, 0.0);          // no force before touch
  EXPECT_LE(first_touch, step * 1.0001);  // ... and a bond on the first overlapping step
  EXPECT_GE(last_bonded, dc);
  EXPECT_LT(first_free, dc);
  EXPECT_LE(last_bonded - first_free, step * 1.0001);
  EXPECT_LT(worst_curve_err, 1e-6);
}

// The same path through the engine's neighbour list and force stage (positions prescribed,
// velocities zero), for a sphere pair and a sphere on a plane: the bond must stay listed down
// to d_c (interaction range), the tensile maximum is F_c (2 %) and it breaks at d_c.
struct PathResult {
  double first_touch = 1e9, max_tensile = 0, last_bonded = 1e9, first_free = -1e9, step = 0;
};

PathResult quasi_static_path(bool plane) {
  Model m = sphere_model(kR, sticky(), {"jkr", "none", "mindlin", "none", {}});
  if (plane) m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  World w(std::move(m));
  const double Rstar = plane ? kR : 0.5 * kR;
  const double dc = contact::jkr::critical_overlap(Rstar, sticky().gamma, estar(sticky()));
  w.add_clump(0, {0, 0, 5 * kR});
  if (!plane) w.add_clump(0, {0, 0, 8 * kR});
  w.prepare();
  const Model& md = w.model();
  State& s = w.state();
  const int n = 20003;  // path points do not fall on d_c exactly
  PathResult r;
  const double dlo = 2 * dc, dhi = -3 * dc;
  r.step = (dhi - dlo) / n;
  for (int i = 0; i <= 2 * n; ++i) {
    const double d = i <= n ? dlo + i * r.step : dhi - (i - n) * r.step;
    if (plane) {
      s.pos[0] = {0, 0, kR - d};
    } else {
      s.pos[0] = {0, 0, 5 * kR};
      s.pos[1] = {0, 0, 5 * kR + 2 * kR - d};
    }
    update_spheres(md, s);
    update_neighbours(md, s);
    compute_contacts(md, s);
    const double fn = s.sphere_force[0].z * (plane ? 1 : -1);  // along n, > 0 repulsive
    const bool active = s.sphere_force[0].z != 0;
    if (i <= n) {
      if (active && r.first_touch > 1e8) r.first_touch = d;
    } else if (active) {
      r.max_tensile = std::max(r.max_tensile, -fn);
      r.last_bonded = d;
    } else if (r.first_free < -1e8) {
      r.first_free = d;
    }
  }
  return r;
}

class JkrPath : public ::testing::TestWithParam<bool> {};

TEST_P(JkrPath, ForceStagePullOffWithin2PercentBondAtTouchBreakAtCriticalOverlap) {
  const bool plane = GetParam();
  const double Rstar = plane ? kR : 0.5 * kR;
  const PathResult r = quasi_static_path(plane);
  const double Fc = 3 * kPi * sticky().gamma * Rstar;
  const double dc = -0.75 * std::cbrt(kPi * kPi * 4 * sticky().gamma * sticky().gamma * Rstar /
                                      (estar(sticky()) * estar(sticky())));
  std::printf("%s: max tensile %.6g N vs F_c %.6g N (err %.4f %%), break in [%.5g, %.5g] m, "
              "d_c %.5g m\n",
              plane ? "sphere-plane" : "sphere-sphere", r.max_tensile, Fc,
              100 * (r.max_tensile / Fc - 1), r.first_free, r.last_bonded, dc);
  EXPECT_LT(std::abs(r.max_tensile / Fc - 1), 0.02);
  EXPECT_GT(r.first_touch, 0.0);
  EXPECT_LE(r.first_touch, r.step * 1.0001);
  EXPECT_GE(r.last_bonded, dc * (1 + 1e-9));
  EXPECT_LT(r.first_free, dc);
  EXPECT_LE(r.last_bonded - r.first_free, r.step * 1.0001);
}

INSTANTIATE_TEST_SUITE_P(Jkr, JkrPath, ::testing::Values(false, true),
                         [](const auto& info) { return std::string(info.param ? "Plane" : "Pair"); });

// --- sticking velocity (elastic JKR, e = 1) ---
double sticking_velocity(double mstar, double Rstar) {
  return std::sqrt(2 * work_of_separation({Rstar, sticky().gamma, estar(sticky())}) / mstar);
}

// Impact on the plane through the World: true when the sphere leaves (bond broken, moving away).
bool rebounds(double v, double* v_out = nullptr) {
  Model m = sphere_model(kR, sticky(1.0), {"jkr", "viscoelastic_e", "mindlin", "none", {}});
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  World w(std::move(m));
  w.add_clump(0, {0, 0, kR + 2e-9}, {}, {0, 0, -v});
  bool touched = false;
  long bonded_steps = 0;
  // e = 1: once the energy is below the work of separation the bond holds for ever; 20000
  // steps are ~15 oscillations of a stuck sphere (a rebound at 1.15 v_s takes ~2000 steps)
  for (int k = 0; k < 400000 && bonded_steps < 20000; ++k) {
    w.step();
    const bool bonded = w.state().walls.key_of(0, 0) != 0;
    if (bonded) {
      touched = true;
      ++bonded_steps;
    }
    if (touched && !bonded) {
      if (v_out) *v_out = w.state().vel[0].z;
      return w.state().vel[0].z > 0;
    }
  }
  return false;  // still bonded: stuck
}

TEST(JkrImpact, SticksAt0p85AndReboundsAt1p15TheCriticalVelocity) {
  const double vs = sticking_velocity(sphere_mass(kR, sticky().rho), kR);
  double v_out = 0;
  EXPECT_FALSE(rebounds(0.85 * vs)) << "v_s = " << vs;
  EXPECT_TRUE(rebounds(1.15 * vs, &v_out)) << "v_s = " << vs;
  // energy balance: the rebound speed is sqrt(v^2 - v_s^2)
  const double expect = vs * std::sqrt(1.15 * 1.15 - 1);
  std::printf("JKR impact: v_s %.5g m/s; at 1.15 v_s rebound %.5g m/s vs energy balance %.5g\n", vs,
              v_out, expect);
  EXPECT_NEAR(v_out / expect, 1.0, 0.05);
}

// Two equal spheres (m* = m/2, R* = R/2): the same energy balance with the pair's m* and R*.
bool pair_rebounds(double v) {
  Model m = sphere_model(kR, sticky(1.0), {"jkr", "viscoelastic_e", "mindlin", "none", {}});
  World w(std::move(m));
  w.add_clump(0, {-kR - 1e-9, 0, 0}, {}, {0.5 * v, 0, 0});
  w.add_clump(0, {kR + 1e-9, 0, 0}, {}, {-0.5 * v, 0, 0});
  bool touched = false;
  long bonded_steps = 0;
  for (int k = 0; k < 400000 && bonded_steps < 20000; ++k) {
    w.step();
    const bool bonded = w.state().nb.size() > 0 && w.state().nb.history(0).bonded;
    if (bonded) {
      touched = true;
      ++bonded_steps;
    }
    if (touched && !bonded) return w.state().vel[1].x - w.state().vel[0].x > 0;
  }
  return false;
}

TEST(JkrImpact, SpherePairSticksAt0p85AndReboundsAt1p15TheCriticalVelocity) {
  const double vs = sticking_velocity(0.5 * sphere_mass(kR, sticky().rho), 0.5 * kR);
  EXPECT_FALSE(pair_rebounds(0.85 * vs)) << "v_s = " << vs;
  EXPECT_TRUE(pair_rebounds(1.15 * vs)) << "v_s = " << vs;
}

TEST(JkrImpact, BisectedCriticalStickingVelocityWithin15PercentOfTheory) {
  const double vs = sticking_velocity(sphere_mass(kR, sticky().rho), kR);
  double lo = 0.5 * vs, hi = 2 * vs;
  ASSERT_FALSE(rebounds(lo));
  ASSERT_TRUE(rebounds(hi));
  for (int it = 0; it < 8; ++it) {  // resolution 1.5 v_s / 2^9 = 0.3 %
    const double mid = 0.5 * (lo + hi);
    (rebounds(mid) ? hi : lo) = mid;
  }
  const double vcrit = 0.5 * (lo + hi);
  std::printf("JKR impact: simulated v_crit %.5g m/s vs theory %.5g m/s (err %.3f %%, tol 15 %%)\n",
              vcrit, vs, 100 * (vcrit / vs - 1));
  EXPECT_LT(std::abs(vcrit / vs - 1), 0.15);
}

}  // namespace
