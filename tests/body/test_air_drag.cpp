// Air drag (engine/body/air_drag.cpp), the kernel alone and through World::step:
// - the kernel is 3 pi mu d u (1 + 0.15 Re^0.687) against the velocity, pi mu d^3 omega against
//   the spin (to 1e-12), and nothing at zero viscosity;
// - a falling steel sphere of 30 um reaches the Schiller-Naumann terminal velocity (solved
//   here by bisection: 0.201 m/s at Re = 0.40) within 0.1 %, 7.4 % below Stokes' rho g d^2 / (18 mu);
// - in the Stokes limit (100 x the viscosity, Re ~ 1e-4) the speed follows
//   v_t (1 - exp(-t / tau)), tau = rho d^2 / (18 mu), within 0.3 % of v_t;
// - a spinning sphere slows as exp(-t / tau_r), tau_r = rho d^2 / (60 mu), within 0.2 %;
// - an unknown body force is an error that lists the known ones.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/body/body_force.h"
#include "engine/contact/registry.h"
#include "engine/core/world.h"
#include "engine/util/errors.h"

using namespace spreadlab;

namespace {

constexpr double kMuAir = 1.8e-5, kRhoAir = 1.2, kRho = 7980, kD = 30e-6;

Model one_sphere_in_air(double mu, double dt, Vec3 gravity) {
  Model m;
  Material steel;
  steel.rho = kRho;
  steel.E = 1e2;  // no contact happens; soft, so that the Rayleigh-time check allows dt ~ tau / 1000
  m.materials.push_back(steel);
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, 0.5 * kD}});
  m.types.push_back(t);
  m.stepping.dt = dt;
  m.stepping.gravity = gravity;
  m.stepping.max_speed = 100;
  m.body_forces.push_back(body::make_body_force("air_drag"));
  m.air.viscosity = mu;
  m.air.density = kRhoAir;
  return m;
}

// m g = 3 pi mu d v (1 + 0.15 Re^0.687), solved for v by bisection.
double schiller_naumann_terminal(double mu) {
  const double weight = kRho * std::numbers::pi / 6 * kD * kD * kD * 9.81;
  double lo = 0, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double v = 0.5 * (lo + hi), re = kRhoAir * v * kD / mu;
    (3 * std::numbers::pi * mu * kD * v * (1 + 0.15 * std::pow(re, 0.687)) > weight ? hi : lo) = v;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(AirDrag, KernelIsStokesWithTheSchillerNaumannCorrectionAgainstTheMotion) {
  const body::BodyForce f = body::make_body_force("air_drag");
  const body::Air air{kMuAir, kRhoAir};
  const Vec3 u{0.3, 0, -0.4};  // |u| = 0.5 m/s: Re = 1.2 * 0.5 * 30e-6 / 1.8e-5 = 1
  const Vec3 w{0, 2e3, 0};
  Vec3 F{1, 2, 3}, T{4, 5, 6};
  f.fn(air, {kD, u, w}, F, T);
  const double c = 3 * std::numbers::pi * kMuAir * kD * 1.15;
  EXPECT_NEAR(F.x, 1 - c * 0.3, 1e-12 * c);
  EXPECT_NEAR(F.y, 2, 1e-12 * c);
  EXPECT_NEAR(F.z, 3 + c * 0.4, 1e-12 * c);
  const double ct = std::numbers::pi * kMuAir * kD * kD * kD;
  EXPECT_NEAR(T.x, 4, 1e-12);
  EXPECT_NEAR(T.y, 5 - ct * 2e3, 1e-12 * ct * 2e3);
  EXPECT_NEAR(T.z, 6, 1e-12);
  Vec3 F0, T0;
  f.fn(body::Air{0, kRhoAir}, {kD, u, w}, F0, T0);  // vacuum
  EXPECT_EQ(norm(F0), 0);
  EXPECT_EQ(norm(T0), 0);
}

TEST(AirDrag, FallingSphereReachesTheSchillerNaumannTerminalVelocityWithinPointOnePercent) {
  const double vt = schiller_naumann_terminal(kMuAir);
  const double v_stokes = kRho * 9.81 * kD * kD / (18 * kMuAir);
  EXPECT_LT(vt, 0.95 * v_stokes);  // the correction matters at Re ~ 0.4
  const double tau = v_stokes / 9.81;
  World w(one_sphere_in_air(kMuAir, tau / 1000, {0, 0, -9.81}));
  w.add_clump(0, {0, 0, 0});
  w.run(12000);  // 12 tau
  EXPECT_NEAR(-w.state().vel[0].z, vt, 1e-3 * vt);
  EXPECT_NEAR(w.state().vel[0].x, 0, 1e-15);
}

TEST(AirDrag, StokesLimitApproachesTerminalVelocityExponentially) {
  const double mu = 100 * kMuAir;
  const double tau = kRho * kD * kD / (18 * mu), vt = 9.81 * tau;
  World w(one_sphere_in_air(mu, tau / 1000, {0, 0, -9.81}));
  w.add_clump(0, {0, 0, 0});
  for (int k = 1; k <= 3; ++k) {
    w.run(1000);  // t = k tau
    const double expected = vt * (1 - std::exp(-w.state().time / tau));
    EXPECT_NEAR(-w.state().vel[0].z, expected, 3e-3 * vt) << "t = " << k << " tau";
  }
}

TEST(AirDrag, SpinDecaysWithTheStokesRotationalTorque) {
  const double tau_r = kRho * kD * kD / (60 * kMuAir);
  World w(one_sphere_in_air(kMuAir, tau_r / 2000, {0, 0, 0}));
  const double w0 = 1e4;
  w.add_clump(0, {0, 0, 0}, {}, {}, {0, 0, w0});
  w.run(2000);  // t = tau_r
  EXPECT_NEAR(w.state().omega[0].z / w0, std::exp(-w.state().time / tau_r), 2e-3);
}

TEST(AirDrag, UnknownBodyForceIsAnErrorListingTheKnownOnes) {
  try {
    body::make_body_force("wind");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'wind'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("air_drag"), std::string::npos) << e.what();
  }
  EXPECT_EQ(body::describe_body_forces().size(), body::body_force_names().size());
}
