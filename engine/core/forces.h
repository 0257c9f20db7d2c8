// The force stages: sphere-sphere and sphere-wall contacts (compute_contacts), then the sums
// onto clumps with gravity (reduce_to_clumps). Both are deterministic whatever the thread
// count: every pair is evaluated once into its own slot and gathered in a fixed order.
#pragma once

namespace spreadlab {

struct Model;
struct State;

// Writes nb.f/ti/tj/touching/hist, sphere_force, sphere_torque, wall_contacts.
void compute_contacts(const Model& model, State& state);
// Writes force (incl. gravity) and torque of every clump from its spheres.
void reduce_to_clumps(const Model& model, State& state);

}  // namespace spreadlab
