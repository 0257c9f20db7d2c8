// Body forces: forces of a field on a whole clump (air drag), added to gravity by
// reduce_to_clumps. Each is a stateless kernel registered in body_forces.def; a Model holds the
// ones its scene switches on.
#pragma once
#include <string>
#include <vector>

#include "engine/core/vec3.h"

namespace spreadlab::body {

// The surrounding gas (still: the fluid velocity is zero everywhere).
struct Air {
  double viscosity = 0;      // Pa s, dynamic viscosity mu (the scene's multiplier applied)
  double density = 1.2;      // kg/m^3, for the particle Reynolds number
};

// What a kernel sees of one clump: its volume-equivalent diameter and its motion.
struct Body {
  double d_v = 0;            // m, volume-equivalent diameter (6 V / pi)^(1/3)
  Vec3 vel;                  // m/s, centre-of-mass velocity (the half-step velocity of Verlet)
  Vec3 omega;                // rad/s, angular velocity, world frame
};

// Adds the body force and its torque about the centre of mass to F and T.
using BodyForceFn = void (*)(const Air& air, const Body& b, Vec3& F, Vec3& T);

struct BodyForce {
  std::string name;
  BodyForceFn fn = nullptr;
};

// The registered force of that name; throws InputError naming it and the known names.
BodyForce make_body_force(const std::string& name);
std::vector<std::string> body_force_names();
// "name: formula" of every registered body force, for --help and docs.
std::vector<std::string> describe_body_forces();

namespace kernels {
#define BODY(name, fn, doc) void fn(const Air& air, const Body& b, Vec3& F, Vec3& T);
#include "engine/body/body_forces.def"
#undef BODY
}  // namespace kernels

}  // namespace spreadlab::body
