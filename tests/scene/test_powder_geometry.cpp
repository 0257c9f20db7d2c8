// Geometry of sphere unions for the powder: projected area, resting pose, aspect ratio.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "engine/scene/powder.h"

using namespace spreadlab;
using namespace spreadlab::powder;

namespace {

double lens_union_area(double r, double d) {  // two discs of radius r, centres d apart
  const double lens = 2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d);
  return 2 * std::numbers::pi * r * r - lens;
}

double support_height(const std::vector<SphereSpec>& s, const Vec3& d, const Vec3& com) {
  double h = -1e300;
  for (const auto& sp : s) h = std::max(h, dot(sp.centre - com, d) + sp.radius);
  return h;
}

}  // namespace

TEST(PowderShapeGeometry, ProjectedAreaOfADiscAndALens) {
  EXPECT_NEAR(projected_area({{{0.3, -0.2, 5}, 1.0}}) / std::numbers::pi, 1.0, 1e-4);
  for (double d : {0.2, 0.9, 1.5}) {
    const std::vector<SphereSpec> s = {{{0, 0, 0}, 1.0}, {{d, 0, 0.7}, 1.0}};
    EXPECT_NEAR(projected_area(s) / lens_union_area(1.0, d), 1.0, 1e-4) << d;
  }
  // apart: the sum of the two discs
  EXPECT_NEAR(projected_area({{{0, 0, 0}, 1.0}, {{0, 3, 0}, 0.5}}) / (1.25 * std::numbers::pi), 1.0, 1e-4);
}

TEST(PowderShapeGeometry, AVerticalDoubletLiesDown) {
  const std::vector<SphereSpec> s = {{{0, 0, 0}, 1.0}, {{0, 0, 1.2}, 1.0}};
  const std::vector<SphereSpec> r = at_rest(s);
  EXPECT_NEAR(r[0].centre.z, r[1].centre.z, 1e-6);  // both spheres on the plane
  EXPECT_NEAR(projected_area_diameter(s), std::sqrt(4 * lens_union_area(1.0, 1.2) / std::numbers::pi), 1e-4);
  EXPECT_NEAR(aspect_ratio(s), 3.2 / 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(aspect_ratio({{{1, 2, 3}, 0.5}}), 1.0);
}

TEST(PowderShapeGeometry, AFlatClusterLiesFlat) {
  // three spheres in the x-z plane: at rest they lie in a horizontal plane
  const std::vector<SphereSpec> s = {{{0, 0, 0}, 0.5}, {{0.6, 0, 0.1}, 0.45}, {{0.2, 0, 0.6}, 0.5}};
  const std::vector<SphereSpec> r = at_rest(s);
  double zlo = 1e9, zhi = -1e9;
  for (const auto& sp : r) {
    zlo = std::min(zlo, sp.centre.z - sp.radius);
    zhi = std::max(zhi, sp.centre.z + sp.radius);
  }
  EXPECT_LT(zhi - zlo, 1.1);  // the thickness, not the width (~1.5)
}

TEST(PowderShapeGeometry, RestPoseIsTheLowestCentreOfMass) {
  const std::vector<SphereSpec> s = {
      {{0, 0, 0}, 0.5}, {{0.45, 0.1, 0.1}, 0.3}, {{-0.2, 0.4, -0.1}, 0.25}, {{0.1, -0.3, 0.35}, 0.2}};
  const std::vector<SphereSpec> r = at_rest(s);
  const ClumpTemplate T = make_clump_template(r);
  const double h_rest = support_height(r, {0, 0, -1}, T.com_in_input);
  std::mt19937_64 g(3);
  double h_min = 1e300;
  for (int i = 0; i < 20000; ++i) {
    const double z = 2 * uniform01(g) - 1, phi = 2 * std::numbers::pi * uniform01(g);
    const double q = std::sqrt(1 - z * z);
    h_min = std::min(h_min, support_height(r, {q * std::cos(phi), q * std::sin(phi), z}, T.com_in_input));
  }
  EXPECT_LE(h_rest, h_min + 1e-6);
  EXPECT_NEAR(norm(T.com_in_input), 0.0, 1e-4);  // centred on the union's centre of mass
  // rotations keep the shape: same projected-area diameter at rest, same aspect ratio
  EXPECT_NEAR(projected_area_diameter(r), projected_area_diameter(s), 1e-4);
  EXPECT_NEAR(aspect_ratio(r), aspect_ratio(s), 1e-4);
}
