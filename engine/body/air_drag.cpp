// Air drag (physics.md section 8.6): a clump moving through still air, taken as its
// volume-equivalent sphere. Translation: Stokes drag 3 pi mu d u with the Schiller-Naumann
// correction (1 + 0.15 Re^0.687), good to about 5 % up to Re = 800 (Clift, Grace & Weber 1978);
// here Re < 1 (d < 60 um, |u| < 1 m/s). Rotation: the Stokes torque pi mu d^3 omega of a sphere
// (Re_omega is tiny). Buoyancy (rho_air / rho = 1.5e-4) and added mass are left out.
// The fluid is at rest: the air the blade pushes is not modelled.
#include <cmath>
#include <numbers>

#include "engine/body/body_force.h"

namespace spreadlab::body::kernels {

void air_drag(const Air& air, const Body& b, Vec3& F, Vec3& T) {
  const double mu = air.viscosity;
  if (!(mu > 0)) return;
  const double speed = norm(b.vel);
  const double re = air.density * speed * b.d_v / mu;
  const double stokes = 3 * std::numbers::pi * mu * b.d_v;
  const double correction = re > 0 ? 1 + 0.15 * std::pow(re, 0.687) : 1.0;
  F -= (stokes * correction) * b.vel;
  T -= (std::numbers::pi * mu * b.d_v * b.d_v * b.d_v) * b.omega;
}

}  // namespace spreadlab::body::kernels
