// Restitution of the EDEM/Tsuji viscoelastic damping with the Hertz spring: the rebound speed
// ratio of a head-on impact must equal the coefficient of restitution e of the material
// (physics.md section 3), for a sphere on a plane and for two equal spheres.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/contact/impact.h"

using namespace spreadlab;
using namespace spreadlab::testing;

namespace {

constexpr double kR = 10e-6;       // m
constexpr double kV = 0.1;         // m/s, impact speed
constexpr double kTol = 0.02;      // relative, issue 2

Material material(double e) {
  Material mat;
  mat.restitution = e;
  mat.friction = 0.5;
  return mat;
}

class Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Restitution, SpherePlaneReboundRatioEqualsEWithin2Percent) {
  const double e = GetParam();
  const ImpactResult r = impact_plane(sphere_model(kR, material(e)), kR, kV);
  ASSERT_TRUE(r.separated);
  const double err = std::abs(r.ratio / e - 1);
  std::printf("sphere-plane e = %.2f: rebound ratio %.5f, error %.3f %% (tol 2 %%)\n", e, r.ratio,
              100 * err);
  EXPECT_LT(err, kTol);
}

TEST_P(Restitution, SphereSphereReboundRatioEqualsEWithin2Percent) {
  const double e = GetParam();
  const ImpactResult r = impact_pair(sphere_model(kR, material(e)), kR, kV);
  ASSERT_TRUE(r.separated);
  const double err = std::abs(r.ratio / e - 1);
  std::printf("sphere-sphere e = %.2f: rebound ratio %.5f, error %.3f %% (tol 2 %%)\n", e, r.ratio,
              100 * err);
  EXPECT_LT(err, kTol);
}

// The damping of the Tsuji form makes e independent of the impact speed: a ten times faster
// impact rebounds with the same ratio (within the same 2 %).
TEST_P(Restitution, ReboundRatioIndependentOfImpactSpeedWithin2Percent) {
  const double e = GetParam();
  const ImpactResult slow = impact_plane(sphere_model(kR, material(e)), kR, 0.2 * kV);
  const ImpactResult fast = impact_plane(sphere_model(kR, material(e)), kR, 5 * kV);
  ASSERT_TRUE(slow.separated && fast.separated);
  EXPECT_LT(std::abs(slow.ratio / e - 1), kTol);
  EXPECT_LT(std::abs(fast.ratio / e - 1), kTol);
}

INSTANTIATE_TEST_SUITE_P(E, Restitution, ::testing::Values(0.3, 0.64, 0.9),
                         [](const auto& info) {
                           char name[16];
                           std::snprintf(name, sizeof name, "e%02d",
                                         static_cast<int>(100 * info.param + 0.5));
                           return std::string(name);
                         });

}  // namespace
