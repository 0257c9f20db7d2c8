// Time integration: velocity Verlet (kick-drift-kick) for translation and, for rotation, the
// symplectic splitting of Dullweber, Leimkuhler & McLachlan (1997) for the free rigid body in
// its principal frame: the world angular momentum is kicked by the torque, then the body is
// rotated by the sequence of exact rotations about principal axes x(h/2) y(h/2) z(h) y(h/2)
// x(h/2). Torque-free, |L| and L are conserved to round-off and the energy error stays bounded
// (O(dt^2), no drift); spheres (isotropic inertia) rotate exactly.
#pragma once
#include <cstddef>

namespace spreadlab {

struct Model;
struct State;
struct ClumpLoad;

// First half-kick with the current forces, drift of positions and orientations by dt, and the
// angular velocities for the new orientation. Wraps y into [0, width) when periodic.
void integrate_first_half(const Model& model, State& state);
// Second half-kick with the new forces (the last sums: kick_load); updates the angular
// velocities; advances time.
void integrate_second_half(const Model& model, State& state);
// omega from angular momentum and orientation, for every clump (used after setup too).
void update_omega(const Model& model, State& state);
// Sphere world positions and offsets from the clump poses.
void update_spheres(const Model& model, State& state);

// The same stages for one clump c (World::step fuses them into one loop per phase; the stages
// above are loops over these).
void first_half_clump(const Model& model, State& state, size_t c);
// first_half_clump of clumps c and c + 1: when both rotate in general (not isotropic), their
// rotations side by side in the two lanes of a vector register, the same operations, so the same
// bits as one at a time (tests/core/test_integrate.cpp). Returns whether the lanes were used
// (false: a clump isotropic, or a lane outside the series' range, so one at a time).
bool first_half_clump_pair(const Model& model, State& state, size_t c);
// The same for clumps c .. c + 3 in the four lanes of an AVX2 vector where the CPU has AVX2
// (checked once at run time), else as two pairs; the same bits either way. Returns whether the
// four lanes were used (without AVX2: whether both pairs' lanes were).
bool first_half_clump_quad(const Model& model, State& state, size_t c);
// The same for clumps c .. c + 7 in the eight lanes of an AVX-512 vector, where the CPU has
// AVX-512 and all eight are general rotations (not isotropic); the same bits. Returns whether
// it did them (false: nothing done, the caller takes them as quads).
bool first_half_clump_oct(const Model& model, State& state, size_t c);
// first_half_clump of clumps c0 .. c1 - 1 (at most kFirstHalfGathered) where the CPU has
// AVX-512: the general rotations gathered wherever they sit, eight at a time in its lanes (then
// four, then one), the others one at a time; the same bits (each clump's own state alone is read
// and written). Returns false (nothing done) without AVX-512. For beds of mixed types, where
// eight general clumps in a row are rare (the paper's powder, whose shapes include spheres).
inline constexpr size_t kFirstHalfGathered = 64;
bool first_half_clumps_gathered(const Model& model, State& state, size_t c0, size_t c1);
// first_half_clump of clumps c0 .. c1 - 1 (at most 4): four, else pairs, else one at a time.
void first_half_clumps(const Model& model, State& state, size_t c0, size_t c1);
// first_half_clumps and spheres_clump of clumps c0 .. c1 - 1 (at most 4) when every one is a
// plain sphere (one sphere at the centre of an isotropic type, no body forces): the same
// operations in the same order, so the same bits, without the rotation's dispatch, the
// repeated type lookups and the calls. Returns false (and does nothing) otherwise.
bool first_half_plain_spheres(const Model& model, State& state, size_t c0, size_t c1);
// reduce_clump and second_half_clump of clumps c0 .. c1 - 1 (at most 4) in the same case, or false.
bool second_half_plain_spheres(const Model& model, State& state, size_t c0, size_t c1);
// first_half_plain_spheres of clumps c .. c + 7 in the eight lanes of AVX-512 vectors, where
// the CPU has it and all eight are plain spheres (no body forces); the same bits
// (plain_spheres_lanes.cpp). Returns false (nothing done) otherwise.
bool first_half_plain_sphere_oct(const Model& model, State& state, size_t c);
// second_half_plain_spheres of clumps c .. c + 7 the same way, with World::step's blow-up test:
// bad becomes at least the largest of the eight whose |v|^2 is not <= vmax2 or whose position is
// not finite.
bool second_half_plain_sphere_oct(const Model& model, State& state, size_t c, double vmax2, long& bad);
bool cpu_has_avx2();
// AVX-512 F, DQ and VL (the eight lanes of the contacts, forces.cpp, and of first_half_clump_oct)
bool cpu_has_avx512();
void spheres_clump(const Model& model, State& state, size_t c);
// spheres_clump of clumps c0 .. c1 - 1 (at most 4, or 8 as two quads): four in AVX2 lanes where
// the CPU has it; the same bits.
void spheres_clumps(const Model& model, State& state, size_t c0, size_t c1);
// with the load the force stage just summed (reduce_clump); time is not advanced
void second_half_clump(const Model& model, State& state, size_t c, const ClumpLoad& load);
// second_half_clump of clumps c and c + 1 with their loads, omega in the lanes as above
void second_half_clump_pair(const Model& model, State& state, size_t c, const ClumpLoad& load_c,
                            const ClumpLoad& load_c1);

}  // namespace spreadlab
