// Eight consecutive Vec3s (a State array's entries i .. i + 7) as three AVX-512 vectors in their
// memory order, x0 y0 z0 x1 y1 z1 x2 y2 | z2 x3 y3 z3 x4 y4 z4 x5 | y5 z5 x6 y6 z6 x7 y7 z7: an
// operation that treats x, y and z alike (a kick, a drift, a difference) runs on them as they
// lie, with no transposition; per-sphere scalars are spread to their three coordinates
// (per_sphere), the y coordinates picked by a mask (kFlatY), and a per-sphere sum of the three
// coordinates takes one transposition to one lane per sphere (sphere_major). Every operation is
// the scalar code's, lane by lane, so the bits are the scalar path's.
//
// Helpers for functions compiled for AVX-512 (SPREADLAB_TARGET_AVX512) alone: they are marked
// for that target so that they inline there; call them only where the CPU has it
// (integrate.h cpu_has_avx512).
#pragma once
#include <cstring>

#include "engine/contact/kernels_lanes.h"
#include "engine/core/vec3.h"
#include "engine/util/simd_targets.h"

namespace spreadlab::flat8 {

using V8 = contact::lanes::V8;
using M8 = contact::lanes::M8;  // a comparison's lanes (-1 true, 0 false); also the shuffles' indices

#define SPREADLAB_FLAT8 __attribute__((target(SPREADLAB_TARGET_AVX512), always_inline)) inline

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as packed doubles");

struct Flat {
  V8 v[3];
};

SPREADLAB_FLAT8 Flat load(const Vec3* p) {
  Flat f;
  std::memcpy(f.v, p, sizeof f.v);
  return f;
}
SPREADLAB_FLAT8 void store(Vec3* p, const Flat& f) { std::memcpy(p, f.v, sizeof f.v); }
// eight CloseList offsets (three floats each, in the same order), widened to doubles
SPREADLAB_FLAT8 Flat load_floats(const float* p) {
  float f[24];
  std::memcpy(f, p, sizeof f);
  Flat r;
  for (int k = 0; k < 3; ++k)
    r.v[k] = V8{f[8 * k], f[8 * k + 1], f[8 * k + 2], f[8 * k + 3], f[8 * k + 4], f[8 * k + 5], f[8 * k + 6], f[8 * k + 7]};
  return r;
}

// the y coordinates' lanes of each vector
inline constexpr M8 kFlatY[3] = {{0, -1, 0, 0, -1, 0, 0, -1}, {0, 0, -1, 0, 0, -1, 0, 0}, {-1, 0, 0, -1, 0, 0, -1, 0}};

// sphere l's value in its three coordinates' lanes
SPREADLAB_FLAT8 Flat per_sphere(V8 s) {
  return {__builtin_shuffle(s, M8{0, 0, 0, 1, 1, 1, 2, 2}), __builtin_shuffle(s, M8{2, 3, 3, 3, 4, 4, 4, 5}),
          __builtin_shuffle(s, M8{5, 5, 6, 6, 6, 7, 7, 7})};
}
// one Vec3 for every sphere
SPREADLAB_FLAT8 Flat repeated(const Vec3& g) {
  return {V8{g.x, g.y, g.z, g.x, g.y, g.z, g.x, g.y}, V8{g.z, g.x, g.y, g.z, g.x, g.y, g.z, g.x},
          V8{g.y, g.z, g.x, g.y, g.z, g.x, g.y, g.z}};
}

// the x, y and z of the eight spheres, one lane per sphere
SPREADLAB_FLAT8 contact::lanes::X3<V8> sphere_major(const Flat& f) {
  const V8 x = __builtin_shuffle(f.v[0], f.v[1], M8{0, 3, 6, 9, 12, 15, 0, 0});
  const V8 y = __builtin_shuffle(f.v[0], f.v[1], M8{1, 4, 7, 10, 13, 0, 0, 0});
  const V8 z = __builtin_shuffle(f.v[0], f.v[1], M8{2, 5, 8, 11, 14, 0, 0, 0});
  return {__builtin_shuffle(x, f.v[2], M8{0, 1, 2, 3, 4, 5, 10, 13}),
          __builtin_shuffle(y, f.v[2], M8{0, 1, 2, 3, 4, 8, 11, 14}),
          __builtin_shuffle(z, f.v[2], M8{0, 1, 2, 3, 4, 9, 12, 15})};
}
// norm2 of each sphere's Vec3 (dot: x x + y y + z z, in that order)
SPREADLAB_FLAT8 V8 norm2(const Flat& f) {
  const auto q = sphere_major(Flat{{f.v[0] * f.v[0], f.v[1] * f.v[1], f.v[2] * f.v[2]}});
  return q.x + q.y + q.z;
}
// the lanes set in m, as a bit per lane
SPREADLAB_FLAT8 unsigned bits(M8 m) { return _mm512_movepi64_mask(reinterpret_cast<__m512i>(m)); }

}  // namespace spreadlab::flat8
