// Mass properties of clump templates (the UNION of the spheres, overlaps counted once) against
// the analytic two-sphere union. The radical plane of two intersecting spheres (axial position
// x0 = (d^2 + R1^2 - R2^2) / (2 d) from centre 1) splits the union into two disjoint truncated
// spheres: sphere 1 below x0 and sphere 2 above it. Each is a stack of discs of area
// pi (R^2 - s^2), so its volume, axial first and second moments and transverse moment
// (integral of pi rho^4 / 4) are polynomials in the cut position, integrated exactly here.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "engine/contact/registry.h"
#include "engine/core/clump_template.h"
#include "engine/core/model.h"

using namespace spreadlab;

namespace {

constexpr double kPi = std::numbers::pi;

// Integrals over the part of a sphere (radius R, centre 0) with axial coordinate in [lo, hi].
struct Slab {
  double V, S1, S2, T;  // integral of 1, s, s^2 and y^2 (= z^2) over the part
};
Slab slab(double R, double lo, double hi) {
  const double R2 = R * R;
  auto v = [&](double s) { return kPi * (R2 * s - s * s * s / 3); };
  auto s1 = [&](double s) { return kPi * (R2 * s * s / 2 - s * s * s * s / 4); };
  auto s2 = [&](double s) { return kPi * (R2 * s * s * s / 3 - std::pow(s, 5) / 5); };
  auto t = [&](double s) {
    return kPi / 4 * (R2 * R2 * s - 2 * R2 * s * s * s / 3 + std::pow(s, 5) / 5);
  };
  return {v(hi) - v(lo), s1(hi) - s1(lo), s2(hi) - s2(lo), t(hi) - t(lo)};
}

struct Analytic {
  double V;        // m^3
  double com;      // m, along the axis from centre 1
  double I_axial;  // m^5, per unit density
  double I_trans;  // m^5, per unit density, about the centre of mass
};

Analytic two_sphere_union(double R1, double R2, double d) {
  const double x0 = (d * d + R1 * R1 - R2 * R2) / (2 * d);
  const Slab a = slab(R1, -R1, x0);       // sphere 1, s from centre 1
  const Slab b = slab(R2, x0 - d, R2);    // sphere 2, s' = s - d from centre 2
  const double V = a.V + b.V;
  const double M1 = a.S1 + b.S1 + d * b.V;
  const double com = M1 / V;
  const double Q = a.S2 + b.S2 + 2 * d * b.S1 + d * d * b.V - V * com * com;
  const double T = a.T + b.T;
  return {V, com, 2 * T, Q + T};
}

TEST(ClumpTemplate, LoneSphereIsExact) {
  const double r = 7e-6;
  const ClumpTemplate t = make_clump_template({{{1e-6, 2e-6, 3e-6}, r}});
  EXPECT_DOUBLE_EQ(t.volume, 4.0 / 3.0 * kPi * r * r * r);
  EXPECT_DOUBLE_EQ(t.inertia_per_density.x, 0.4 * t.volume * r * r);
  EXPECT_DOUBLE_EQ(t.com_in_input.z, 3e-6);
}

struct Case {
  double R1, R2, d;
};

class TwoSphereUnion : public ::testing::TestWithParam<Case> {};

TEST_P(TwoSphereUnion, VolumeComAndPrincipalMomentsMatchAnalyticLensUnionWithin0p5Percent) {
  const Case c = GetParam();
  const Vec3 u = Vec3{1, 2, 2} * (1.0 / 3.0);  // the axis, tilted in the input frame
  const Vec3 c1{3e-6, -2e-6, 1e-6};
  const ClumpTemplate t = make_clump_template({{c1, c.R1}, {c1 + c.d * u, c.R2}}, "pair");
  const Analytic an = two_sphere_union(c.R1, c.R2, c.d);
  // sanity of the analytic union: between the larger sphere and the sum of both
  const double v1 = 4.0 / 3.0 * kPi * c.R1 * c.R1 * c.R1, v2 = 4.0 / 3.0 * kPi * c.R2 * c.R2 * c.R2;
  ASSERT_GT(an.V, std::max(v1, v2));
  ASSERT_LT(an.V, v1 + v2);

  const double ev = t.volume / an.V - 1;
  const Vec3 com_expect = c1 + an.com * u;
  const double ec = norm(t.com_in_input - com_expect) / (c.R1 + c.R2);
  // principal moments ascending; the axial one is the smallest for these elongated unions
  const Vec3 I = t.inertia_per_density;
  ASSERT_LT(an.I_axial, an.I_trans);
  const double ea = I.x / an.I_axial - 1, et1 = I.y / an.I_trans - 1, et2 = I.z / an.I_trans - 1;
  std::printf("union R1 %.3g R2 %.3g d %.3g: V err %.2e, com err %.2e (of R1+R2), I_axial err "
              "%.2e, I_trans err %.2e %.2e (tol 5e-3)\n",
              c.R1, c.R2, c.d, ev, ec, ea, et1, et2);
  EXPECT_LT(std::abs(ev), 5e-3);
  EXPECT_LT(ec, 5e-3);
  EXPECT_LT(std::abs(ea), 5e-3);
  EXPECT_LT(std::abs(et1), 5e-3);
  EXPECT_LT(std::abs(et2), 5e-3);
  // the principal x axis (smallest moment) is the sphere axis
  const Vec3 ax = rotate(t.principal_to_input, Vec3{1, 0, 0});
  EXPECT_GT(std::abs(dot(ax, u)), 1 - 1e-6);
  // sphere centres in the principal frame lie on the x axis, at -com and d - com
  EXPECT_NEAR(std::abs(t.centres[0].x), an.com, 5e-3 * c.d);
  EXPECT_NEAR(std::abs(t.centres[1].x), c.d - an.com, 5e-3 * c.d);
  EXPECT_NEAR(t.centres[0].y, 0, 1e-3 * c.d);
  EXPECT_NEAR(t.centres[0].z, 0, 1e-3 * c.d);
}

INSTANTIATE_TEST_SUITE_P(Lens, TwoSphereUnion,
                         ::testing::Values(Case{10e-6, 10e-6, 10e-6},  // equal, half overlap
                                           Case{10e-6, 7e-6, 12e-6},   // unequal
                                           Case{10e-6, 5e-6, 7e-6}));  // deep satellite

// Model::finalize turns the per-density values into the type's mass and moments.
TEST(ClumpTemplate, ModelFinalizeScalesByDensity) {
  Model m;
  Material mat;
  mat.rho = 5000;
  m.materials.push_back(mat);
  m.law = contact::make_law({});
  ClumpType ty;
  ty.shape = make_clump_template({{{0, 0, 0}, 10e-6}, {{10e-6, 0, 0}, 10e-6}});
  m.types.push_back(ty);
  m.stepping.dt = 1e-9;
  m.finalize();
  const Analytic an = two_sphere_union(10e-6, 10e-6, 10e-6);
  EXPECT_NEAR(m.types[0].mass / (5000 * an.V), 1.0, 5e-3);
  EXPECT_NEAR(m.types[0].inertia.y / (5000 * an.I_trans), 1.0, 5e-3);
}

}  // namespace
