// Hertz normal force against Hertz's impact theory (Johnson 1985, sec. 11.4): for an elastic
// impact (e = 1, so beta = 0 and no damping) at relative speed v the contact lasts
//   t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5)
// and the force peaks at F_max = (4/3) E* sqrt(R*) d_max^(3/2) with
//   d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
// The speed after the impact equals the speed before.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/contact/impact.h"

using namespace spreadlab;
using namespace spreadlab::testing;

namespace {

constexpr double kR = 10e-6;  // m
constexpr double kTol = 0.03; // relative, issue 2

struct Theory {
  double tc, fmax;
};

Theory hertz_theory(double mstar, double Rstar, double Estar, double v) {
  const double tc = 2.868 * std::pow(mstar * mstar / (Rstar * Estar * Estar * v), 0.2);
  const double dmax = std::pow(15 * mstar * v * v / (16 * Estar * std::sqrt(Rstar)), 0.4);
  return {tc, 4.0 / 3.0 * Estar * std::sqrt(Rstar) * std::pow(dmax, 1.5)};
}

Material elastic() {
  Material mat;
  mat.restitution = 1.0;  // beta = 0
  mat.friction = 0.5;
  return mat;
}

double estar(const Material& a) { return 1.0 / (2 * (1 - a.nu * a.nu) / a.E); }

class HertzImpact : public ::testing::TestWithParam<double> {};

TEST_P(HertzImpact, SpherePlaneContactTimeAndPeakForceWithin3Percent) {
  const double v = GetParam();
  const Material mat = elastic();
  const ImpactResult r = impact_plane(sphere_model(kR, mat), kR, v);
  ASSERT_TRUE(r.separated);
  const Theory th = hertz_theory(sphere_mass(kR, mat.rho), kR, estar(mat), v);
  std::printf("plane v = %g: t_c %.4g s (theory %.4g, err %.3f %%), F_max %.4g N (theory %.4g, "
              "err %.3f %%), rebound %.5f\n",
              v, r.duration, th.tc, 100 * (r.duration / th.tc - 1), r.peak, th.fmax,
              100 * (r.peak / th.fmax - 1), r.ratio);
  EXPECT_LT(std::abs(r.duration / th.tc - 1), kTol);
  EXPECT_LT(std::abs(r.peak / th.fmax - 1), kTol);
  EXPECT_NEAR(r.ratio, 1.0, 1e-3);  // elastic: energy returned
}

TEST_P(HertzImpact, SphereSphereContactTimeAndPeakForceWithin3Percent) {
  const double v = GetParam();
  const Material mat = elastic();
  const ImpactResult r = impact_pair(sphere_model(kR, mat), kR, v);
  ASSERT_TRUE(r.separated);
  const Theory th = hertz_theory(0.5 * sphere_mass(kR, mat.rho), 0.5 * kR, estar(mat), v);
  std::printf("pair v = %g: t_c %.4g s (theory %.4g, err %.3f %%), F_max %.4g N (theory %.4g, "
              "err %.3f %%), rebound %.5f\n",
              v, r.duration, th.tc, 100 * (r.duration / th.tc - 1), r.peak, th.fmax,
              100 * (r.peak / th.fmax - 1), r.ratio);
  EXPECT_LT(std::abs(r.duration / th.tc - 1), kTol);
  EXPECT_LT(std::abs(r.peak / th.fmax - 1), kTol);
  EXPECT_NEAR(r.ratio, 1.0, 1e-3);
}

// Unequal spheres and materials: R* and E* from both sides (physics.md section 3).
TEST(HertzImpact, UnequalSpheresAndMaterialsContactTimeWithin3Percent) {
  Material a = elastic(), b = elastic();
  b.E = 5e9;
  b.nu = 0.25;
  b.rho = 4000;
  b.name = "b";
  const double r1 = 10e-6, r2 = 6e-6, v = 0.2;
  Model m = sphere_model(r1, a);
  m.materials.push_back(b);
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, r2}});
  t.material = 1;
  m.types.push_back(t);
  World w(std::move(m));
  w.add_clump(0, {-r1 - 5e-9, 0, 0}, {}, {0.5 * v, 0, 0});
  w.add_clump(1, {r2 + 5e-9, 0, 0}, {}, {-0.5 * v, 0, 0});
  double duration = 0, peak = 0;
  bool touched = false;
  for (int k = 0; k < 1000000; ++k) {
    w.step();
    const double f = norm(w.state().sphere_force[0]);
    if (f > 0) {
      touched = true;
      duration += w.model().stepping.dt;
      peak = std::max(peak, f);
    } else if (touched) {
      break;
    }
  }
  const double m1 = sphere_mass(r1, a.rho), m2 = sphere_mass(r2, b.rho);
  const double E = 1.0 / ((1 - a.nu * a.nu) / a.E + (1 - b.nu * b.nu) / b.E);
  const Theory th = hertz_theory(m1 * m2 / (m1 + m2), r1 * r2 / (r1 + r2), E, v);
  EXPECT_LT(std::abs(duration / th.tc - 1), kTol) << duration << " vs " << th.tc;
  EXPECT_LT(std::abs(peak / th.fmax - 1), kTol) << peak << " vs " << th.fmax;
}

INSTANTIATE_TEST_SUITE_P(Speed, HertzImpact, ::testing::Values(0.05, 0.5),
                         [](const auto& info) {
                           char name[24];
                           std::snprintf(name, sizeof name, "v%dmm_s",
                                         static_cast<int>(1000 * info.param + 0.5));
                           return std::string(name);
                         });

}  // namespace
