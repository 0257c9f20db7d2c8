// The force stages: sphere-sphere and sphere-wall contacts (compute_contacts), then the sums
// onto clumps with gravity and the body forces (reduce_to_clumps). Both are deterministic whatever the thread
// count: every pair is evaluated once into its own slot and gathered in a fixed order.
#pragma once
#include <cstddef>

namespace spreadlab {

struct Model;
struct State;

// Writes nb.f/tj/touching/hist, sphere_force, sphere_torque, walls. Called inside a
// parallel region, the team shares the work (every thread must call it); outside, it opens one.
void compute_contacts(const Model& model, State& state);
// Writes force (incl. gravity and body forces) and torque of every clump from its spheres.
void reduce_to_clumps(const Model& model, State& state);
// reduce_to_clumps for clump c alone (World::step fuses it with the second half-kick).
void reduce_clump(const Model& model, State& state, size_t c);

}  // namespace spreadlab
