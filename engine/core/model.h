// The Model: everything that stays constant while the simulation steps (MuJoCo's mjModel):
// materials and their pair parameters, clump templates with mass properties, the geometry
// (domain, walls, base, blade shape), the contact law and the time step. Stage functions take
// (const Model&, State&). SI units throughout.
#pragma once
#include <string>
#include <vector>

#include "engine/body/body_force.h"
#include "engine/contact/law.h"
#include "engine/core/clump_template.h"
#include "engine/core/vec3.h"

namespace spreadlab {

struct Material {
  std::string name = "steel";
  double E = 2.1e9;          // Pa, Young's modulus (the simulation's, possibly scaled)
  double nu = 0.3;           // -, Poisson's ratio
  double rho = 7980;         // kg/m^3, density
  double restitution = 0.64; // -, coefficient of restitution against this material
  double friction = 0.5;     // -, sliding friction
  double gamma = 0;          // J/m^2, surface energy (JKR)
  double rolling_friction = 0; // -, rolling friction coefficient mu_r
};

// A body-frame template in use, with its material: mass properties per clump type.
struct ClumpType {
  ClumpTemplate shape;
  int material = 0;
  double mass = 0;           // kg
  Vec3 inertia;              // kg m^2, principal moments
  // derived by Model::finalize() for the integrator (no division per clump and step)
  double inv_mass = 0;       // 1/kg
  Vec3 inv_inertia;          // 1/(kg m^2), per principal axis
  bool isotropic = false;    // the three moments equal (spheres): omega = L / I
  bool lone_at_origin = false;  // one sphere whose centre is +0 in every bit: no rotated offset
  // a plain sphere: nothing of it depends on its orientation (integrate.cpp's lean kicks)
  bool plain_sphere() const { return lone_at_origin && isotropic; }
  double d_v = 0;            // m, volume-equivalent diameter (body forces)
};

struct Plane {               // infinite plane; particles live on the side `normal` points to
  Vec3 point, normal;
  int material = 0;
};

struct CylinderBase {        // rough base: cylinders along y, centres x_first + k pitch, z_axis
  bool enabled = false;
  double x_first = 0, pitch = 45e-6, radius = 22.5e-6, z_axis = -22.5e-6;  // m
  int count = 0;
  int material = 0;
};

struct BladeShape {          // the blade: a box spanning all y; its pose lives in State::blade
  bool enabled = false;
  double thickness = 9e-4;   // m, along x (the front face pushes in +x)
  double height = 2e-3;      // m, from the lower edge up
  int material = 0;
};

struct Domain {
  bool periodic_y = false;
  double width = 0;          // m, y in [0, width) when periodic
  double x_min = 0, x_max = 0;  // m, extent of the base (and end walls if set)
};

// Parameters the integrator and checks use.
struct Stepping {
  double dt = 1e-8;          // s
  Vec3 gravity{0, 0, -9.81}; // m/s^2
  double skin = 0;           // m, Verlet skin (0 = choose 0.4 x smallest radius)
  // Tune the skin as the run goes, by the measured cost per step, within [skin / 8, 4 skin]
  // (engine/core/skin_tuner.h): the same bits either way; false = `skin` throughout.
  bool skin_tune = false;
  // m/s (default 100 U): a clump faster than this for kOverSpeedSteps steps in a row, or
  // kHardSpeedFactor times faster at once, is a blow-up (check_state)
  double max_speed = 8.0;
  // World::step runs systems with fewer spheres on one thread (a barrier then costs more than
  // the work); results are the same either way. 0 = always use the OpenMP threads.
  int parallel_min_spheres = 2048;
  // The widest vector lanes in which the sphere-sphere contacts of the fast JKR law are
  // evaluated, several at a time (engine/contact/kernels_lanes.h): 8 = AVX-512 where the CPU has
  // it, else AVX2; 4 = AVX2 at most; 0 = one at a time always. The same bits at every width
  // (tests/core/test_pair_lanes.cpp); the narrower widths are there for those tests.
  int contact_lane_width = 8;
  // Move the cuts between the threads' ranges of the step's loops so that their measured times
  // even out (engine/core/loop_split.h): the same bits either way; false = even counts.
  bool balance_threads = true;
  // Let the pair rows test only the close list's entries (engine/core/close_list.h): the same
  // bits either way (tests/core/test_close_list.cpp); false = every entry of each row.
  bool close_list = true;
};

struct Model {
  std::vector<Material> materials;
  std::vector<ClumpType> types;
  Domain domain;
  std::vector<Plane> planes;
  CylinderBase base;
  BladeShape blade;
  Stepping stepping;
  contact::Law law;
  // Forces of a field on whole clumps (body_forces.def), added to gravity; empty = none.
  std::vector<body::BodyForce> body_forces;
  body::Air air;                 // the gas they act through (air drag)
  // pair_params[i * n + j] for materials i, j (symmetric), derived by finalize().
  std::vector<contact::PairParams> pair_params;
  double interaction_range = 0;  // m, largest separation at which a bond/bridge still acts
  bool compound_types = false;   // a type that is not a plain sphere (several spheres, or one off
                                 // its centre): stores_clump_load (finalize)
  double liquid_volume = 0;      // m^3 per contact (capillary effect), copied into pair_params
  double rolling_eta = 0.3;      // -, rolling viscous damping ratio (epsd)
  struct FrictionOverride {
    int a, b;
    double mu;
  };
  // Pair friction set directly (e.g. particle-base), applied after the material means.
  std::vector<FrictionOverride> friction_overrides;

  const contact::PairParams& pair(int mi, int mj) const {
    return pair_params[static_cast<size_t>(mi) * materials.size() + static_cast<size_t>(mj)];
  }
  double min_sphere_radius() const;
  double max_sphere_radius() const;

  // Derives pair parameters, type masses and inertias, the interaction range and the skin.
  // Call after filling materials, types and law. Throws InputError on inconsistent input.
  void finalize();
};

// Whether the clumps keep their force and torque from one step's sums to the next step's first
// half-kick (State::force, torque; 48 B per clump): with body forces, which depend on the
// velocity at the time of the sums (the second half-kick then changes it), and with multi-sphere
// clumps, whose sums (a loop over their spheres with a cross product each) cost more than the
// 48 B (session 20: clumps-paper-lite ~2 % faster). A system of plain spheres alone sums them
// again in the first half-kick, in the same operations: the same bits either way.
inline bool stores_clump_load(const Model& m) { return !m.body_forces.empty() || m.compound_types; }

// Effective pair parameters for materials a and b (physics.md section 3); restitution,
// friction, rolling friction: the mean of the two; gamma: sqrt(gamma_a gamma_b).
contact::PairParams make_pair_params(const Material& a, const Material& b);

// Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
double rayleigh_time(double radius, const Material& m);
// The smallest Rayleigh time over all clump types (their smallest sphere, their material).
double rayleigh_time(const Model& model);

}  // namespace spreadlab
