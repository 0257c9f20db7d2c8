// first_half_plain_spheres and second_half_plain_spheres (integrate.cpp) for eight plain spheres
// at once in AVX-512 lanes, their Vec3s as they lie in the State's arrays (flat8.h): the same
// operations in the same order per coordinate, so the same bits
// (tests/core/test_plain_spheres_lanes.cpp).
// On a sphere bed these kicks were 14 % of a step one sphere at a time (spheres-5k, 1 thread,
// session 27), most of it the per-sphere scalar loads and stores of five Vec3 arrays.
#include <cmath>

#include "engine/core/flat8.h"
#include "engine/core/integrate.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace spreadlab {

namespace {

using contact::lanes::avx512::bcast;  // (kernels_lanes.h's, for the same target)
using flat8::Flat;
using flat8::V8;

// The eight clumps' per-sphere scalars, or false: not eight plain spheres (integrate.cpp
// plain_spheres: no body forces, plain_sphere types). Each has one sphere, so theirs are the
// eight consecutive spheres from clump c's first.
struct PlainOct {
  V8 h_inv_mass, inv_inertia, mass;  // s/kg (h / m), 1/(kg m^2), kg
};
__attribute__((target(SPREADLAB_TARGET_AVX512), always_inline)) inline bool plain_oct(const Model& m, const State& s,
                                                                                       size_t c, double h,
                                                                                       PlainOct& o) {
  if (!m.body_forces.empty()) return false;
  for (size_t k = 0; k < 8; ++k) {
    const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c + k])];
    if (!t.plain_sphere()) return false;
    o.h_inv_mass[k] = h * t.inv_mass;
    o.inv_inertia[k] = t.inv_inertia.x;
    o.mass[k] = s.clump_contact[c + k].mass;
  }
  return true;
}

// lone_sphere_load of the eight: F = mass g + f, T = 0 + t (forces.h)
__attribute__((target(SPREADLAB_TARGET_AVX512), always_inline)) inline void plain_loads(const Model& m,
                                                                                        const State& s, size_t i,
                                                                                        const PlainOct& o, Flat& F,
                                                                                        Flat& T) {
  const Flat mass = flat8::per_sphere(o.mass), g = flat8::repeated(m.stepping.gravity);
  const Flat f = flat8::load(&s.sphere_force[i]), t = flat8::load(&s.sphere_torque[i]);
  for (int k = 0; k < 3; ++k) {
    F.v[k] = g.v[k] * mass.v[k] + f.v[k];
    T.v[k] = bcast<V8>(0.0) + t.v[k];
  }
}

}  // namespace

__attribute__((target(SPREADLAB_TARGET_AVX512), flatten)) static bool first_half_plain_sphere_oct_avx512(const Model& m,
                                                                                                        State& s,
                                                                                                        size_t c) {
  const double dt = m.stepping.dt, h = 0.5 * dt, width = m.domain.periodic_y ? m.domain.width : 0.0;
  PlainOct o;
  if (!plain_oct(m, s, c, h, o)) return false;
  const size_t i = static_cast<size_t>(s.clump_first_sphere[c]);
  Flat F, T;
  plain_loads(m, s, i, o, F, T);
  const Flat hm = flat8::per_sphere(o.h_inv_mass), ii = flat8::per_sphere(o.inv_inertia);
  Flat vel = flat8::load(&s.vel[c]), L = flat8::load(&s.angmom[c]), p = flat8::load(&s.pos[c]), w, sp;
  for (int k = 0; k < 3; ++k) {  // kick_drift_by
    vel.v[k] = vel.v[k] + F.v[k] * hm.v[k];
    L.v[k] = L.v[k] + T.v[k] * h;
    p.v[k] = p.v[k] + vel.v[k] * dt;
    if (width > 0) {  // y into [0, width): below 0 + width, else at or above width - width
      const auto y = flat8::kFlatY[k];
      const auto below = y & (p.v[k] < 0.0), above = y & ~below & (p.v[k] >= width);
      p.v[k] = below ? p.v[k] + width : (above ? p.v[k] - width : p.v[k]);
    }
    w.v[k] = L.v[k] * ii.v[k];    // first_half_clump's sphere branch
    sp.v[k] = p.v[k] + bcast<V8>(0.0);  // spheres_clump's lone branch: pos + (+0)
  }
  flat8::store(&s.vel[c], vel);
  flat8::store(&s.angmom[c], L);
  flat8::store(&s.pos[c], p);
  flat8::store(&s.omega[c], w);
  flat8::store(&s.sphere_offset[i], Flat{{bcast<V8>(0.0), bcast<V8>(0.0), bcast<V8>(0.0)}});
  flat8::store(&s.sphere_pos[i], sp);
  return true;
}

__attribute__((target(SPREADLAB_TARGET_AVX512), flatten)) static bool second_half_plain_sphere_oct_avx512(
    const Model& m, State& s, size_t c, double vmax2, long& bad) {
  const double h = 0.5 * m.stepping.dt;
  PlainOct o;
  if (!plain_oct(m, s, c, h, o)) return false;
  const size_t i = static_cast<size_t>(s.clump_first_sphere[c]);
  Flat F, T;
  plain_loads(m, s, i, o, F, T);
  if (stores_clump_load(m)) {  // (reduce_clump's)
    flat8::store(&s.force[c], F);
    flat8::store(&s.torque[c], T);
  }
  const Flat hm = flat8::per_sphere(o.h_inv_mass), ii = flat8::per_sphere(o.inv_inertia);
  Flat vel = flat8::load(&s.vel[c]), L = flat8::load(&s.angmom[c]), w;
  for (int k = 0; k < 3; ++k) {  // kick_by, omega_of (isotropic)
    vel.v[k] = vel.v[k] + F.v[k] * hm.v[k];
    L.v[k] = L.v[k] + T.v[k] * h;
    w.v[k] = L.v[k] * ii.v[k];
  }
  flat8::store(&s.vel[c], vel);
  flat8::store(&s.angmom[c], L);
  flat8::store(&s.omega[c], w);
  // World::step's blow-up test: |v|^2 above vmax^2 (or NaN), or a position not finite
  const auto p = flat8::sphere_major(flat8::load(&s.pos[c]));
  const V8 sum = p.x + p.y + p.z;
  const unsigned flagged = flat8::bits(~(flat8::norm2(vel) <= vmax2) | ~(sum - sum == 0.0));
  if (flagged) bad = std::max(bad, static_cast<long>(c) + 31 - __builtin_clz(flagged));
  return true;
}

bool first_half_plain_sphere_oct(const Model& m, State& s, size_t c) {
  return cpu_has_avx512() && first_half_plain_sphere_oct_avx512(m, s, c);
}

bool second_half_plain_sphere_oct(const Model& m, State& s, size_t c, double vmax2, long& bad) {
  return cpu_has_avx512() && second_half_plain_sphere_oct_avx512(m, s, c, vmax2, bad);
}

}  // namespace spreadlab
