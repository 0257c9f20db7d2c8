// The sphere-sphere contact of the fast law jkr + viscoelastic_e + mindlin (no rolling, no
// extras) for several contacts at once, one per lane of a vector: four in AVX2 lanes (V4,
// namespace lanes::avx2) or eight in AVX-512 lanes (V8, namespace lanes::avx512). The geometry
// from the two spheres' positions and motions (engine/core/pair_geom.h), the JKR contact radius
// by the warm-started Newton iteration (jkr.h), the EDEM damping and the Mindlin spring with its
// Coulomb limit (kernels.h). Each lane performs the scalar code's operations in the scalar
// code's order (IEEE operations are exact per lane, and -ffp-contract=off keeps them unfused),
// so a lane gets the scalar path's bits at either width; branches become selects of both
// sides, and the Newton iteration runs until every lane has stopped where the scalar loop would
// (a stopped lane is frozen). Test: tests/core/test_pair_lanes.cpp (random contacts against
// contact::evaluate_fast, bit for bit, at both widths).
//
// Only the common case runs in the lanes: a bonded JKR contact at overlap >= 0 with a warm
// start that the scalar code accepts (aux > 0, g' > 0, the first step within a factor 2) and
// derived jkr_c, jkr_k. Any other lane (a new contact, a stretched bond at negative overlap
// that may break, a cold start, gamma = 0) is reported not `ok` and the caller evaluates it by
// the scalar path.
//
// The functions are written once (kernels_lanes_body.inc) and compiled twice, once for each
// target: GCC inlines a function only into one compiled for the same or a wider target, so a
// template marked for AVX2 could not call AVX-512 intrinsics, and one compiled for AVX2 runs
// its eight lanes as pairs of AVX2 registers with 16 instead of 32 registers (measured: the
// AVX-512-compiled eight lanes took spheres-5k from 79.5-79.9 to 74.9-75.8 ns per sphere-step
// on one thread, the eight lanes compiled for AVX2 gained nothing; docs/performance.md, session
// 26). lanes::avx2 may be called only where the CPU has AVX2 (engine/core/integrate.h
// cpu_has_avx2), lanes::avx512 only where it has AVX-512 F, DQ and VL (cpu_has_avx512).
#pragma once
#include <immintrin.h>

#include <numbers>

#include "engine/util/simd_targets.h"

namespace spreadlab::contact::lanes {

using V4 = double __attribute__((vector_size(32)));
using M4 = decltype(V4{} > V4{});  // a comparison's lanes: -1 true, 0 false
using V8 = double __attribute__((vector_size(64)));
using M8 = decltype(V8{} > V8{});
template <class V>
using MaskOf = decltype(V{} > V{});
template <class V>
constexpr int kLanes = static_cast<int>(sizeof(V) / sizeof(double));

// Three coordinates of N lanes each (x of every lane, then y, then z).
template <class V>
struct X3 {
  V x, y, z;
};
// Lane l of a as a T with x, y, z (a Vec3): how the callers take each lane's result.
template <class T, class V>
inline T lane(const X3<V>& a, int l) {
  return {a.x[l], a.y[l], a.z[l]};
}

// One lane per contact between sphere i (the row's) and sphere j (the entry's partner).
template <class V>
struct PairLanesIn {
  X3<V> d;                      // m, pos_i - pos_j (minimum image in y)
  V dist2, ri, rj;              // m^2, m, m
  X3<V> vel_i, omega_i, off_i;  // the clumps' velocity (m/s), angular velocity (rad/s), and the
  X3<V> vel_j, omega_j, off_j;  //   sphere's offset from its clump's centre (m)
  V mass_i, mass_j;             // kg, the clumps' masses
  V Estar, Gstar, beta, mu, gamma, jkr_c, jkr_k, jkr_break3;  // the pair's parameters (PairParams)
  X3<V> tangential;             // m, History::tangential
  V aux;                        // m^1/2, History::aux (the float, widened)
  MaskOf<V> ok;                 // lanes the caller found eligible so far: bonded, params derived
  double dt = 0;                // s
};

template <class V>
struct PairLanesOut {
  X3<V> F;           // N, force on i
  X3<V> torque_i;    // N m, cross(li, F) + 0: what pair_row adds to sphere i's torque
  X3<V> torque_j;    // N m, cross(lj, -F) - 0: the torque on j that the gather adds
  X3<V> tangential;  // m, the new History::tangential
  V sqrt_a;          // m^1/2, the new History::aux before its rounding to float
  MaskOf<V> ok;      // lanes whose result is the scalar path's; the others are to be redone
};

namespace avx2 {
#define SPREADLAB_LANES_TARGET SPREADLAB_TARGET_AVX2
#define SPREADLAB_LANES_AVX512 0
#include "engine/contact/kernels_lanes_body.inc"
#undef SPREADLAB_LANES_AVX512
#undef SPREADLAB_LANES_TARGET
}  // namespace avx2

namespace avx512 {
#define SPREADLAB_LANES_TARGET SPREADLAB_TARGET_AVX512
#define SPREADLAB_LANES_AVX512 1
#include "engine/contact/kernels_lanes_body.inc"
#undef SPREADLAB_LANES_AVX512
#undef SPREADLAB_LANES_TARGET
}  // namespace avx512

}  // namespace spreadlab::contact::lanes
