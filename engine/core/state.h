// The State: everything that changes while stepping (MuJoCo's mjData), as a structure of
// arrays. Each array names its unit and the stage of World::step() that writes it:
//   move_geometry -> update_spheres -> update_neighbours -> compute_contacts -> reduce_to_clumps
//   -> integrate (the second half-kick) -> check_state.
// Spheres are stored clump by clump: the spheres of clump c are
// [clump_first_sphere[c], clump_first_sphere[c+1]).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/contact/law.h"
#include "engine/core/neighbours.h"
#include "engine/core/vec3.h"
#include "engine/core/wall_slots.h"

namespace spreadlab {

struct BladeState {          // written by move_geometry (and by commands between steps)
  double x_front = 0;        // m, x of the front (pushing) face
  double z_edge = 0;         // m, height of the lower edge above the base tops (z = 0)
  double speed = 0;          // m/s, current velocity in +x
  double target_z_edge = 0;  // m, the edge moves towards this height at lift_speed
  double lift_speed = 0.08;  // m/s, vertical speed while moving to target_z_edge
  double vz = 0;             // m/s, current vertical velocity (for contact kinematics)
};

// A clump's mass and material as the force stage reads them per contact (a copy of its type's).
struct ClumpContactParams {
  double mass = 0;   // kg
  int material = 0;  // index into Model::materials
};

struct State {
  double time = 0;           // s, simulated time (integrate)
  int64_t step = 0;          // steps taken (integrate)

  // --- clumps (size n_clumps) ---
  std::vector<int> clump_type;          // index into Model::types (setup)
  std::vector<int> clump_first_sphere;  // size n_clumps + 1 (setup)
  std::vector<Vec3> pos;                // m, centre of mass (integrate)
  std::vector<Quat> quat;               // body(principal)->world rotation (integrate; a lone sphere's stays as inserted)
  std::vector<Vec3> vel;                // m/s (integrate)
  std::vector<Vec3> angmom;             // kg m^2/s, angular momentum, world frame (integrate)
  std::vector<Vec3> omega;              // rad/s, angular velocity, world frame (integrate)
  // N, total force incl. gravity, and N m, torque about the centre of mass (reduce_to_clumps),
  // kept for the next first half-kick only where stores_clump_load (body forces, multi-sphere
  // clumps); else empty
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  // copies of each clump's type's mass and material for the contacts (World::prepare,
  // set_ready, permute_clumps: refresh_clump_contact), so that a contact reads one 16-byte entry
  // of its clump instead of the clump's type: with one type per clump (the paper's powder) and
  // the clumps in Morton order that lookup jumped across the types array
  std::vector<ClumpContactParams> clump_contact;

  // --- spheres (size n_spheres) ---
  std::vector<int> sphere_clump;        // owning clump (setup)
  std::vector<double> sphere_radius;    // m (setup)
  std::vector<Vec3> sphere_pos;         // m, world centre; y NOT wrapped (update_spheres)
  std::vector<Vec3> sphere_offset;      // m, centre - clump centre of mass (update_spheres)
  std::vector<Vec3> sphere_force;       // N, contact force (compute_contacts)
  std::vector<Vec3> sphere_torque;      // N m, contact torque about the sphere centre (compute_contacts)
  WallSlots walls;                      // wall contacts, a block of slots per sphere that
                                        // touches a wall (compute_contacts; wall_slots.h)

  // --- sphere-sphere contacts: Verlet list with history (update_neighbours, compute_contacts)
  NeighbourList nb;

  BladeState blade;          // (move_geometry)

  size_t n_clumps() const { return pos.size(); }
  size_t n_spheres() const { return sphere_pos.size(); }
};

}  // namespace spreadlab
