// Mindlin tangential force with the Coulomb limit, on the incline: a flat three-sphere
// triangle (it cannot roll) lies on a plane tilted by theta. It sticks when tan(theta) < mu;
// otherwise it slides with a = g (sin(theta) - mu cos(theta)) (1 %).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/contact/registry.h"
#include "engine/core/world.h"

using namespace spreadlab;

namespace {

constexpr double kMu = 0.5;
constexpr double kG = 9.81;
constexpr double kR = 10e-6;

struct Slide {
  double a;      // m/s^2, mean downslope acceleration over the measuring window
  double speed;  // m/s, downslope speed at the end
  double travel; // m, downslope travel over the measuring window
  double T;      // s, length of the measuring window
};

Slide incline(double theta) {
  Model m;
  Material mat;
  mat.friction = kMu;
  mat.restitution = 0.3;  // the normal bounce settles quickly
  m.materials.push_back(mat);
  m.law = contact::make_law({});
  ClumpType t;
  const double rho = 10e-6;  // circumradius of the triangle of sphere centres (side 17.3 um)
  std::vector<SphereSpec> sp;
  for (int k = 0; k < 3; ++k) {
    const double ang = 2 * std::numbers::pi * k / 3 + 0.3;
    sp.push_back({{rho * std::cos(ang), rho * std::sin(ang), 0}, kR});
  }
  t.shape = make_clump_template(sp, "triangle");
  m.types.push_back(t);
  const Vec3 n{-std::sin(theta), 0, std::cos(theta)};
  m.planes.push_back({{0, 0, 0}, n, 0});
  m.stepping.dt = 2e-8;  // 0.19 T_R
  m.stepping.gravity = {0, 0, -kG};
  World w(std::move(m));
  // the triangle's plane parallel to the incline, its spheres just touching it
  const Quat q = axis_angle({0, 1, 0}, -theta) * w.model().types[0].shape.principal_to_input;
  w.add_clump(0, kR * n, q);
  const Vec3 down{-std::cos(theta), 0, -std::sin(theta)};
  const int settle = 5000, measure = 10000;  // 1e-4 s settling (~15 normal periods), 2e-4 s
  w.run(settle);
  const double v1 = dot(w.state().vel[0], down), x1 = dot(w.state().pos[0], down);
  const double t1 = w.state().time;
  w.run(measure);
  const double v2 = dot(w.state().vel[0], down), x2 = dot(w.state().pos[0], down);
  const double T = w.state().time - t1;
  return {(v2 - v1) / T, v2, x2 - x1, T};
}

class Incline : public ::testing::TestWithParam<double> {};  // tan(theta) / mu

TEST_P(Incline, SticksBelowFrictionAngleElseSlidesWithCoulombAccelerationWithin1Percent) {
  const double theta = std::atan(GetParam() * kMu);
  const Slide s = incline(theta);
  const double free_slide = kG * std::sin(theta);  // acceleration without friction
  if (std::tan(theta) < kMu) {
    std::printf("incline tan %.3f < mu: speed %.3e m/s, travel %.3e m over %.3g s\n",
                std::tan(theta), s.speed, s.travel, s.T);
    // stuck: moves less than 1e-6 of a frictionless slide over the window
    EXPECT_LT(std::abs(s.travel), 1e-6 * 0.5 * free_slide * s.T * s.T);
    EXPECT_LT(std::abs(s.speed), 1e-6 * free_slide * s.T);
  } else {
    const double a = kG * (std::sin(theta) - kMu * std::cos(theta));
    std::printf("incline tan %.3f > mu: a = %.6g m/s^2 vs g(sin - mu cos) = %.6g (err %.3f %%, "
                "tol 1 %%)\n",
                std::tan(theta), s.a, a, 100 * (s.a / a - 1));
    EXPECT_LT(std::abs(s.a / a - 1), 0.01);
  }
}

INSTANTIATE_TEST_SUITE_P(TanOverMu, Incline, ::testing::Values(0.5, 0.9, 1.1, 1.6),
                         [](const auto& info) {
                           return "tan_over_mu_" + std::to_string(static_cast<int>(10 * info.param + 0.5));
                         });

}  // namespace
