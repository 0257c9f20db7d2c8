// The force stages: sphere-sphere and sphere-wall contacts (compute_contacts), then the sums
// onto clumps with gravity and the body forces (reduce_to_clumps). Both are deterministic whatever the thread
// count: every pair is evaluated once into its own slot and gathered in a fixed order.
#pragma once
#include <cstddef>

#include "engine/core/vec3.h"

namespace spreadlab {

struct Model;
struct State;
struct StepSplits;
struct CloseList;

// Pair rows per block of the rows' loop (and per call of its vector lanes path): a block's near
// entries stay in L1; the rows' split (StepSplits::rows) counts blocks of this many rows.
inline constexpr size_t kPairRowBlock = 32;

// Writes nb.slots/tj/touching, sphere_force, sphere_torque, walls. Called inside a
// parallel region, the team shares the work (every thread must call it); outside, it opens one.
// splits (World's, may be null: even splits): the threads' shares of the pair rows and the
// gather, and their times there (loop_split.h); they change no result bit. With splits, each
// thread gathers the spheres of its clump pairs (StepSplits::gather_second_half) and returns
// without waiting for the others: the caller sums onto those clumps on the same thread, and
// hands out the wall slots (WallSlots::apply_pending) once the team is done.
// close (World's, may be null): where valid, the entries the rows test (close_list.h; built for
// this state); otherwise every entry of each row. It changes no result bit either.
void compute_contacts(const Model& model, State& state, StepSplits* splits = nullptr, const CloseList* close = nullptr);
// How many sphere-sphere contacts compute_contacts evaluates at a time in vector lanes: 8 in
// AVX-512 lanes, 4 in AVX2 lanes, 0 one at a time (the JKR fast law with no rolling springs
// takes the lanes, up to Stepping::contact_lane_width and what the CPU has); the results are
// the same bits at every width.
int contact_lanes(const Model& model, const State& state);
// The total force (N, incl. gravity) and torque (N m, about the centre of mass) on a clump.
struct ClumpLoad {
  Vec3 force, torque;
};
// The load of a clump that is one sphere at its centre (no lever arm): gravity (mass, g) plus
// the sphere's force f, and +0 plus its torque t (contact_load's lone-sphere branch, and the
// lean kicks of integrate.cpp: one formula, so the same bits).
inline ClumpLoad lone_sphere_load(double mass, const Vec3& g, const Vec3& f, const Vec3& t) {
  Vec3 F = mass * g, T;
  F += f;
  T += t;
  return {F, T};
}
// The sums onto clump c of its spheres' contact forces and torques, with gravity and the body
// forces; kept in State::force/torque where stores_clump_load (model.h).
ClumpLoad reduce_clump(const Model& model, State& state, size_t c);
// reduce_clump for every clump (the stored loads, where they are stored).
void reduce_to_clumps(const Model& model, State& state);
// The load of the last sums, for the first half-kick: the stored one, or (no body forces) the
// spheres' forces summed again, bit for bit as reduce_clump summed them. Call before the
// clump's sphere offsets are updated (the sums' lever arms are those of the forces' step).
ClumpLoad kick_load(const Model& model, const State& state, size_t c);
// Fills State::clump_contact from the clumps' types (after clumps were added, reordered or loaded).
void refresh_clump_contact(const Model& model, State& state);
// Sizes State::force/torque to the model: one per clump where stores_clump_load (filled by
// reduce_to_clumps from the sphere forces when they were missing), none otherwise.
void size_clump_loads(const Model& model, State& state);

}  // namespace spreadlab
