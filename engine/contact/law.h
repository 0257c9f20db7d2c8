// The contact law as pluggable sub-models (as LAMMPS GRANULAR's gran_sub_mod_*): a normal
// model, a damping model, a tangential model, a rolling model and optional extra pair forces
// (effects such as capillary bridges). Each is a stateless kernel in its own file; the only
// state is the per-contact History, owned by the caller. registry.cpp maps names to kernels.
//
// Sign conventions (all kernels): n is the unit normal pointing from the partner (sphere j or
// the wall) to sphere i; forces returned are those ON sphere i; overlap > 0 is compression.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/vec3.h"

namespace spreadlab::contact {

// Parameters of one material pair, derived once at setup (Model::pair_params).
struct PairParams {
  double Estar = 0;    // Pa, 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double Gstar = 0;    // Pa, 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
  double beta = 0;     // -, ln(e)/sqrt(ln(e)^2+pi^2) (negative; 0 = no damping)
  double mu = 0;       // -, sliding friction coefficient
  double gamma = 0;    // J/m^2, surface energy (JKR: work of adhesion is 2 gamma)
  double mu_r = 0;     // -, rolling friction coefficient
  double eta_r = 0.3;  // -, rolling viscous damping ratio (type C model)
  double liquid_volume = 0;   // m^3 per contact, capillary bridges (effect)
  double liquid_tension = 0.072;  // N/m, surface tension of the bridge liquid
  double contact_angle = 0.0;     // rad, liquid contact angle
  // Derived once by Model::finalize (0 = not derived; kernels then compute them):
  double jkr_c = 0;    // m^1/2, sqrt(4 pi gamma / E*): d = a^2/R* - jkr_c sqrt(a)
  double jkr_k = 0;    // N/m^1.5, 4 sqrt(pi gamma E*): F = 4 E* a^3/(3 R*) - jkr_k a^1.5
  // m^2, critical_overlap(R*)^3 / R*, the same for every R* (d_c = C R*^(1/3), jkr.h): the
  // contact lanes' test that a stretched bond (overlap < 0) holds, without a cube root
  double jkr_break3 = 0;
};

// Geometry and kinematics of one contact, filled by the force stage.
struct Geom {
  double overlap = 0;  // m, delta_n (> 0 compressed; < 0 separated, e.g. a stretched JKR bond)
  double Rstar = 0;    // m, effective radius
  double mstar = 0;    // kg, effective mass (clump masses; a wall has infinite mass)
  double vn = 0;       // m/s, normal relative velocity (v_i - v_j).n at the contact; < 0 approaching
  Vec3 n;              // unit normal, from partner to i
  Vec3 vt;             // m/s, tangential relative velocity of i against the partner at the contact
  Vec3 w_rel;          // rad/s, relative angular velocity omega_i - omega_j
  double dt = 0;       // s, time step
};

// Per-contact history, kept across steps and neighbour rebuilds; zeroed when a contact ends.
// The rolling spring (N m, the elastic rolling torque on i of the type C model) is not in it:
// it is stored apart (NeighbourList::roll, State::walls.roll) and only when the law has a
// rolling model (as LAMMPS sizes a pair's history by its sub-models), so that the paper's case
// (no rolling resistance) neither stores nor streams 24 bytes per entry that stay zero.
struct History {
  Vec3 tangential;     // m, accumulated tangential displacement (in the tangent plane)
  uint32_t bonded = 0; // 1 while a JKR bond / liquid bridge holds
  float aux = 0;       // a normal model's cached value: jkr keeps sqrt(contact radius) here
                       // (m^1/2) as the next step's Newton start; 0 = none
};

// What the normal model returns.
struct Normal {
  double fn = 0;         // N, elastic (+ cohesive) normal force on i along n (> 0 repulsive)
  double sn = 0;         // N/m, normal contact stiffness S_n (used by damping)
  double a = 0;          // m, contact radius (tangential stiffness S_t = 8 G* a)
  double fn_friction = 0;// N, the normal load the Coulomb limit and rolling limit use (>= 0)
  bool active = false;   // false: no contact (history is cleared by the caller)
};

using NormalFn = Normal (*)(const PairParams&, const Geom&, History&);
// Viscous damping coefficient (N s/m) of a contact spring of stiffness S (N/m) between bodies
// of effective mass m*: the normal damping force is -c(S_n) vn, the tangential one -c(S_t) vt.
using DampingFn = double (*)(const PairParams&, double stiffness, double mstar);
// Returns the tangential force on i (N), updating history.tangential.
using TangentialFn = Vec3 (*)(const PairParams&, const Geom&, const Normal&, DampingFn,
                              History&);
// Returns the rolling-resistance torque on i (N m); Rr is the rolling radius (m); spring is the
// contact's elastic rolling torque on i (N m), kept across steps.
using RollingFn = Vec3 (*)(const PairParams&, const Geom&, const Normal&, double Rr, Vec3& spring);
// Extra normal force on i along n (N), e.g. a capillary bridge; may act at negative overlap.
// Returns false when it does not act (so the caller may end the contact).
using ExtraFn = bool (*)(const PairParams&, const Geom&, History&, double& fn_out);
// Largest separation (m, >= 0) at which an extra force or a bond still acts, for the
// neighbour cutoff: pairs farther apart than R_i + R_j + range need not be listed.
using RangeFn = double (*)(const PairParams&, double Rstar);

// One complete law: one kernel per slot (rolling and extras optional).
struct Law {
  NormalFn normal = nullptr;
  DampingFn damping = nullptr;
  TangentialFn tangential = nullptr;
  RollingFn rolling = nullptr;
  std::vector<ExtraFn> extras;
  std::vector<RangeFn> ranges;  // one per law part that acts at negative overlap
  std::string description;      // "hertz + viscoelastic_e + mindlin + ..."
};

}  // namespace spreadlab::contact
