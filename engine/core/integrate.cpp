#include "engine/core/integrate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "engine/core/forces.h"
#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/util/simd_targets.h"

namespace spreadlab {

namespace {

// The rotation of a multi-sphere clump written once for any number type T: double (one clump),
// or a vector of two doubles whose lanes are two clumps (first_half_clump_pair). The operations
// are the same, so each lane gets the bits one clump alone gets (no FMA: -ffp-contract=off).
// The two branches of the scalar code are range tests (the sine series for |x| < 2e-2, the
// one-step renormalisation for | |q|^2 - 1 | < 1e-8): the lanes take the series and the one
// step and report in `ok` whether every lane was in range; if not the pair is redone one clump
// at a time.
template <class T>
struct Rot {
  T qw, qx, qy, qz;  // orientation
  T lx, ly, lz;      // body-frame angular momentum
};

using Lanes = double __attribute__((vector_size(16)));   // two clumps (SSE2, every x86-64)
using Lanes4 = double __attribute__((vector_size(32)));  // four (AVX2, where the CPU has it)
using Lanes8 = double __attribute__((vector_size(64)));  // eight (AVX-512, where the CPU has it)

// Every lane of x within (-lim, lim) (the scalar forms' range tests).
template <class V>
inline bool all_within(const V& x, double lim) {
  const auto in = (x < lim) & (x > -lim);
  for (size_t k = 0; k < sizeof(V) / sizeof(double); ++k)
    if (!in[k]) return false;
  return true;
}

// sine and cosine of the half angle x: the series, or (double only) libm outside its range
inline void half_sin_cos(double x, double& s, double& c, bool&) { sin_cos(x, s, c); }
template <class V>
inline void half_sin_cos(const V& x, V& s, V& c, bool& ok) {
  ok = ok && all_within(x, 2e-2);
  V sinc;
  sinc_cos_series(x * x, sinc, c);
  s = x * sinc;
}

// Exact free rotation about body axis `axis` for time h, given body-frame momentum (r.l*).
// (ix, iy, iz): the inverse principal inertias, per lane.
template <int axis, class T>
inline void rotate_about(const T& h, const T& ix, const T& iy, const T& iz, Rot<T>& r, bool& ok) {
  const T w = axis == 0 ? r.lx * ix : axis == 1 ? r.ly * iy : r.lz * iz;
  const T ang = w * h;
  // the half angle's sine and cosine make the quaternion below; the momentum turns by the
  // full angle, from them by the double-angle formulas (one series or libm call, not two)
  T hs, hc;
  half_sin_cos(0.5 * ang, hs, hc, ok);
  const T s = 2.0 * hs * hc, c = 1.0 - 2.0 * hs * hs;
  // the body turns by +ang about the axis, so body components of L turn by -ang
  const T lx = r.lx, ly = r.ly, lz = r.lz;
  if constexpr (axis == 0) {
    r.ly = c * ly + s * lz;
    r.lz = -s * ly + c * lz;
  } else if constexpr (axis == 1) {
    r.lz = c * lz + s * lx;
    r.lx = -s * lz + c * lx;
  } else {
    r.lx = c * lx + s * ly;
    r.ly = -s * lx + c * ly;
  }
  // q * r for r = (hc, hs e_axis): the product with r's two zero components left out (16 ->
  // 8 multiplications; the terms dropped are exact zeros)
  const T w0 = r.qw, x0 = r.qx, y0 = r.qy, z0 = r.qz;
  if constexpr (axis == 0) {
    r.qw = w0 * hc - x0 * hs, r.qx = w0 * hs + x0 * hc, r.qy = y0 * hc + z0 * hs, r.qz = z0 * hc - y0 * hs;
  } else if constexpr (axis == 1) {
    r.qw = w0 * hc - y0 * hs, r.qx = x0 * hc - z0 * hs, r.qy = w0 * hs + y0 * hc, r.qz = z0 * hc + x0 * hs;
  } else {
    r.qw = w0 * hc - z0 * hs, r.qx = x0 * hc + y0 * hs, r.qy = y0 * hc - x0 * hs, r.qz = w0 * hs + z0 * hc;
  }
}

// omega_of for a general clump (or two in lanes): the world momentum (wx, wy, wz) into the body
// frame, scaled by the inverse principal inertias, back into the world; it becomes omega.
template <class T>
inline void omega_from(const T& ix, const T& iy, const T& iz, const T& qw, const T& qx, const T& qy, const T& qz, T& wx,
                       T& wy, T& wz) {
  const T mx = -qx, my = -qy, mz = -qz;
  rotate_parts(qw, mx, my, mz, wx, wy, wz);
  wx = wx * ix, wy = wy * iy, wz = wz * iz;
  rotate_parts(qw, qx, qy, qz, wx, wy, wz);
}

inline Vec3 omega_of(const Quat& q, const Vec3& L, const ClumpType& t) {
  if (t.isotropic) return t.inv_inertia.x * L;  // no rotation needed
  const Vec3& i = t.inv_inertia;
  Vec3 w = L;
  omega_from(i.x, i.y, i.z, q.w, q.x, q.y, q.z, w.x, w.y, w.z);
  return w;
}

// From the orientation and world momentum (wx, wy, wz) to the new orientation after dt (the
// splitting x(h) y(h) z(dt) y(h) x(h), h = dt / 2), renormalised, and omega there; the world
// momentum is replaced by omega. (ix, iy, iz): the inverse principal inertias, per lane.
// (always inlined: in the gathered octs' function GCC once left it out of line, 15 % slower)
template <class T>
__attribute__((always_inline)) inline void rotate_clump(double h, double dt, const T& ix, const T& iy, const T& iz,
                                                        T& qw, T& qx, T& qy, T& qz, T& wx, T& wy, T& wz, bool& ok) {
  Rot<T> r{qw, qx, qy, qz, wx, wy, wz};
  const T nx = -qx, ny = -qy, nz = -qz;  // rotate_inv: the conjugate
  rotate_parts(qw, nx, ny, nz, r.lx, r.ly, r.lz);
  const T th = T{} + h, tdt = T{} + dt;  // (h, dt > 0: the sum with 0 is exact)
  rotate_about<0>(th, ix, iy, iz, r, ok);
  rotate_about<1>(th, ix, iy, iz, r, ok);
  rotate_about<2>(tdt, ix, iy, iz, r, ok);
  rotate_about<1>(th, ix, iy, iz, r, ok);
  rotate_about<0>(th, ix, iy, iz, r, ok);
  // renormalised: one Newton step from 1 (vec3.h renormalized; the lanes without its fallback)
  if constexpr (std::is_same_v<T, double>) {
    const Quat q = renormalized(Quat{r.qw, r.qx, r.qy, r.qz});
    qw = q.w, qx = q.x, qy = q.y, qz = q.z;
  } else {
    T f, e;
    renormalizing_factor(r.qw, r.qx, r.qy, r.qz, f, e);
    ok = ok && all_within(e, 1e-8);
    qw = r.qw * f, qx = r.qx * f, qy = r.qy * f, qz = r.qz * f;
  }
  omega_from(ix, iy, iz, qw, qx, qy, qz, wx, wy, wz);  // for the new orientation
}

// A clump whose rotation is the general one (not a sphere, not isotropic).
inline bool general_rotation(const ClumpType& t) { return !t.isotropic; }

// The model's constants of the kicks, read once per block of clumps (a store to the state's
// doubles may alias the model's, so the compiler would load them again for every clump).
struct KickConsts {
  double dt, h, width;  // s; s, dt / 2; m, the periodic width (0 = not periodic)
  Vec3 gravity;         // m/s^2
  explicit KickConsts(const Model& m)
      : dt(m.stepping.dt), h(0.5 * m.stepping.dt), width(m.domain.periodic_y ? m.domain.width : 0.0),
        gravity(m.stepping.gravity) {}
};

// The kick and drift of clump c: everything of first_half_clump but the orientation.
// (L: its load, kick_load's)
inline void kick_drift_by(const KickConsts& k, State& s, size_t c, const ClumpType& t, const ClumpLoad& L) {
  const double dt = k.dt, h = k.h, width = k.width;
  s.vel[c] += (h * t.inv_mass) * L.force;
  s.angmom[c] += h * L.torque;
  Vec3 p = s.pos[c] + dt * s.vel[c];
  if (width > 0) {
    if (p.y < 0) p.y += width;
    else if (p.y >= width) p.y -= width;
  }
  s.pos[c] = p;
}
inline void kick_drift(const Model& m, State& s, size_t c, const ClumpType& t) {
  kick_drift_by(KickConsts(m), s, c, t, kick_load(m, s, c));
}

// The general rotation of clump c alone (T = double).
inline void rotate_one(const Model& m, State& s, size_t c, const ClumpType& t) {
  const double dt = m.stepping.dt;
  Quat& q = s.quat[c];
  const Vec3& L = s.angmom[c];
  Vec3 w = L;
  bool ok = true;
  const Vec3& i = t.inv_inertia;
  rotate_clump(0.5 * dt, dt, i.x, i.y, i.z, q.w, q.x, q.y, q.z, w.x, w.y, w.z, ok);
  s.omega[c] = w;
}

}  // namespace

void update_omega(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c)
    s.omega[c] = omega_of(s.quat[c], s.angmom[c], m.types[static_cast<size_t>(s.clump_type[c])]);
}

void first_half_clump(const Model& m, State& s, size_t c) {
  const double dt = m.stepping.dt;
  const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
  kick_drift(m, s, c, t);
  if (t.plain_sphere()) {
    // a sphere: nothing depends on its orientation (no offset to rotate, omega = L / I), so
    // it is not integrated; quat keeps the value it was inserted with (as LIGGGHTS' and
    // LAMMPS' spheres have none). Saves the rotation, its series and the renormalisation.
    s.omega[c] = t.inv_inertia.x * s.angmom[c];
    return;
  }
  if (t.isotropic) {  // one exact rotation about omega
    const Quat q = renormalized(rotation_by(t.inv_inertia.x * s.angmom[c], dt) * s.quat[c]);
    s.quat[c] = q;
    s.omega[c] = omega_of(q, s.angmom[c], t);
    return;
  }
  rotate_one(m, s, c, t);
}

bool first_half_clump_pair(const Model& m, State& s, size_t c) {
  const ClumpType& t0 = m.types[static_cast<size_t>(s.clump_type[c])];
  const ClumpType& t1 = m.types[static_cast<size_t>(s.clump_type[c + 1])];
  if (!general_rotation(t0) || !general_rotation(t1)) {
    first_half_clump(m, s, c);
    first_half_clump(m, s, c + 1);
    return false;
  }
  kick_drift(m, s, c, t0);
  kick_drift(m, s, c + 1, t1);
  const Quat &a = s.quat[c], &b = s.quat[c + 1];
  const Vec3 &la = s.angmom[c], &lb = s.angmom[c + 1];
  Lanes qw{a.w, b.w}, qx{a.x, b.x}, qy{a.y, b.y}, qz{a.z, b.z};
  Lanes wx{la.x, lb.x}, wy{la.y, lb.y}, wz{la.z, lb.z};
  bool ok = true;
  const double dt = m.stepping.dt;
  const Vec3 &i0 = t0.inv_inertia, &i1 = t1.inv_inertia;
  rotate_clump(0.5 * dt, dt, Lanes{i0.x, i1.x}, Lanes{i0.y, i1.y}, Lanes{i0.z, i1.z}, qw, qx, qy, qz, wx, wy, wz, ok);
  if (!ok) {  // a lane out of the series' or the renormalisation's range: one at a time
    rotate_one(m, s, c, t0);
    rotate_one(m, s, c + 1, t1);
    return false;
  }
  s.quat[c] = {qw[0], qx[0], qy[0], qz[0]};
  s.quat[c + 1] = {qw[1], qx[1], qy[1], qz[1]};
  s.omega[c] = {wx[0], wy[0], wz[0]};
  s.omega[c + 1] = {wx[1], wy[1], wz[1]};
  return true;
}

// The first half-kick of the N general clumps c[0] .. c[N - 1] (types t) in the N lanes of V:
// kick_drift each, then their rotations side by side (one at a time if a lane is out of the
// series' range). Returns whether the lanes' results were kept. Inlined into the functions
// below, which compile it for their targets (it has no target of its own).
template <class V, size_t N>
__attribute__((always_inline)) inline bool first_half_general_lanes(const Model& m, State& s, const size_t* c,
                                                                   const ClumpType* const* t) {
  for (size_t k = 0; k < N; ++k) kick_drift(m, s, c[k], *t[k]);
  V qw, qx, qy, qz, wx, wy, wz, ix, iy, iz;
  for (size_t k = 0; k < N; ++k) {
    const Quat& q = s.quat[c[k]];
    const Vec3 &l = s.angmom[c[k]], &i = t[k]->inv_inertia;
    qw[k] = q.w, qx[k] = q.x, qy[k] = q.y, qz[k] = q.z;
    wx[k] = l.x, wy[k] = l.y, wz[k] = l.z;
    ix[k] = i.x, iy[k] = i.y, iz[k] = i.z;
  }
  bool ok = true;
  const double dt = m.stepping.dt;
  rotate_clump(0.5 * dt, dt, ix, iy, iz, qw, qx, qy, qz, wx, wy, wz, ok);
  if (!ok) {
    for (size_t k = 0; k < N; ++k) rotate_one(m, s, c[k], *t[k]);
    return false;
  }
  for (size_t k = 0; k < N; ++k) {
    s.quat[c[k]] = {qw[k], qx[k], qy[k], qz[k]};
    s.omega[c[k]] = {wx[k], wy[k], wz[k]};
  }
  return true;
}
// c, c + 1, .. c + N - 1
template <size_t N>
inline std::array<size_t, N> consecutive(size_t c) {
  std::array<size_t, N> a;
  for (size_t k = 0; k < N; ++k) a[k] = c + k;
  return a;
}

// Four clumps in AVX2 lanes; compiled for AVX2 alone (flatten: the templates above are inlined
// into it and so compiled for AVX2 too), called only where the CPU has it.
__attribute__((target("avx2"), flatten)) static bool first_half_clump_quad_avx2(const Model& m, State& s, size_t c) {
  const ClumpType* t[4];
  for (size_t k = 0; k < 4; ++k) t[k] = &m.types[static_cast<size_t>(s.clump_type[c + k])];
  if (!general_rotation(*t[0]) || !general_rotation(*t[1]) || !general_rotation(*t[2]) || !general_rotation(*t[3])) {
    first_half_clump_pair(m, s, c);
    first_half_clump_pair(m, s, c + 2);
    return false;
  }
  return first_half_general_lanes<Lanes4, 4>(m, s, consecutive<4>(c).data(), t);
}

// Eight clumps in AVX-512 lanes, the same way; nothing done unless all eight are general.
__attribute__((target(SPREADLAB_TARGET_AVX512), flatten)) static bool first_half_clump_oct_avx512(const Model& m,
                                                                                                 State& s, size_t c) {
  const ClumpType* t[8];
  for (size_t k = 0; k < 8; ++k) {
    t[k] = &m.types[static_cast<size_t>(s.clump_type[c + k])];
    if (!general_rotation(*t[k])) return false;
  }
  first_half_general_lanes<Lanes8, 8>(m, s, consecutive<8>(c).data(), t);
  return true;
}

// Eight general clumps c[0] .. c[7] wherever they sit, and four, in the lanes (flatten: one
// function each, as first_half_clump_oct_avx512; with both and the others' first_half_clump in
// one flattened function GCC left the eight lanes' rotate_clump out of line, 15 % slower).
__attribute__((target(SPREADLAB_TARGET_AVX512), flatten)) static void first_half_general_oct_avx512(
    const Model& m, State& s, const size_t* c, const ClumpType* const* t) {
  first_half_general_lanes<Lanes8, 8>(m, s, c, t);
}
__attribute__((target("avx2"), flatten)) static void first_half_general_quad_avx2(const Model& m, State& s,
                                                                                 const size_t* c,
                                                                                 const ClumpType* const* t) {
  first_half_general_lanes<Lanes4, 4>(m, s, c, t);
}

bool cpu_has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

bool cpu_has_avx512() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl");
  return yes;
}

bool first_half_clump_quad(const Model& m, State& s, size_t c) {
  if (cpu_has_avx2()) return first_half_clump_quad_avx2(m, s, c);
  const bool a = first_half_clump_pair(m, s, c), b = first_half_clump_pair(m, s, c + 2);
  return a && b;
}

bool first_half_clump_oct(const Model& m, State& s, size_t c) {
  return cpu_has_avx512() && first_half_clump_oct_avx512(m, s, c);
}

bool first_half_clumps_gathered(const Model& m, State& s, size_t c0, size_t c1) {
  if (c1 - c0 > kFirstHalfGathered || !cpu_has_avx512()) return false;
  size_t g[kFirstHalfGathered];
  const ClumpType* t[kFirstHalfGathered];
  size_t n = 0;
  for (size_t c = c0; c < c1; ++c) {
    const ClumpType& ty = m.types[static_cast<size_t>(s.clump_type[c])];
    if (general_rotation(ty)) {
      g[n] = c;
      t[n++] = &ty;
    } else {
      first_half_clump(m, s, c);
    }
  }
  // each clump's kick and rotation read and write its own state alone: the order changes no bit
  size_t k = 0;
  for (; k + 8 <= n; k += 8) first_half_general_oct_avx512(m, s, g + k, t + k);
  for (; k + 4 <= n; k += 4) first_half_general_quad_avx2(m, s, g + k, t + k);
  for (; k < n; ++k) first_half_clump(m, s, g[k]);
  return true;
}

// The second half-kick of clump c's momenta.
inline void kick_by(double h, State& s, size_t c, const ClumpType& t, const ClumpLoad& L) {
  s.vel[c] += (h * t.inv_mass) * L.force;
  s.angmom[c] += h * L.torque;
}
inline void kick(const Model& m, State& s, size_t c, const ClumpType& t, const ClumpLoad& L) {
  kick_by(0.5 * m.stepping.dt, s, c, t, L);
}

void second_half_clump(const Model& m, State& s, size_t c, const ClumpLoad& L) {
  const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
  kick(m, s, c, t, L);
  s.omega[c] = omega_of(s.quat[c], s.angmom[c], t);
}

void second_half_clump_pair(const Model& m, State& s, size_t c, const ClumpLoad& L0, const ClumpLoad& L1) {
  const ClumpType& t0 = m.types[static_cast<size_t>(s.clump_type[c])];
  const ClumpType& t1 = m.types[static_cast<size_t>(s.clump_type[c + 1])];
  if (!general_rotation(t0) || !general_rotation(t1)) {
    second_half_clump(m, s, c, L0);
    second_half_clump(m, s, c + 1, L1);
    return;
  }
  kick(m, s, c, t0, L0);
  kick(m, s, c + 1, t1, L1);
  const Quat &a = s.quat[c], &b = s.quat[c + 1];
  const Vec3 &la = s.angmom[c], &lb = s.angmom[c + 1];
  Lanes wx{la.x, lb.x}, wy{la.y, lb.y}, wz{la.z, lb.z};
  const Vec3 &i0 = t0.inv_inertia, &i1 = t1.inv_inertia;
  omega_from(Lanes{i0.x, i1.x}, Lanes{i0.y, i1.y}, Lanes{i0.z, i1.z}, Lanes{a.w, b.w}, Lanes{a.x, b.x}, Lanes{a.y, b.y},
             Lanes{a.z, b.z}, wx, wy, wz);
  s.omega[c] = {wx[0], wy[0], wz[0]};
  s.omega[c + 1] = {wx[1], wy[1], wz[1]};
}

void spheres_clump(const Model& m, State& s, size_t c) {
  const ClumpType& type = m.types[static_cast<size_t>(s.clump_type[c])];
  const ClumpTemplate& t = type.shape;
  const int first = s.clump_first_sphere[c];
  if (type.lone_at_origin) {  // rotate(q, +0) is +0 for every unit q: the same bits, no rotation
    s.sphere_offset[first] = Vec3{};
    s.sphere_pos[first] = s.pos[c] + Vec3{};  // (+ 0: -0 becomes +0, as in the sum below)
    return;
  }
  // two spheres at a time in the lanes (rotate_parts: the operations of rotate, so its bits)
  const Quat& q = s.quat[c];
  const Lanes qw{q.w, q.w}, qx{q.x, q.x}, qy{q.y, q.y}, qz{q.z, q.z};
  const size_t n = t.centres.size();
  size_t k = 0;
  for (; k + 1 < n; k += 2) {
    const Vec3 &a = t.centres[k], &b = t.centres[k + 1];
    Lanes vx{a.x, b.x}, vy{a.y, b.y}, vz{a.z, b.z};
    rotate_parts(qw, qx, qy, qz, vx, vy, vz);
    for (size_t l = 0; l < 2; ++l) {
      const Vec3 off{vx[l], vy[l], vz[l]};
      s.sphere_offset[first + k + l] = off;
      s.sphere_pos[first + k + l] = s.pos[c] + off;
    }
  }
  if (k < n) {
    const Vec3 off = rotate(q, t.centres[k]);
    s.sphere_offset[first + k] = off;
    s.sphere_pos[first + k] = s.pos[c] + off;
  }
}

// spheres_clump of clumps c .. c + 3, sphere k of each clump in lane k of an AVX2 vector (a
// clump with fewer spheres repeats its last one in its lane, not stored): rotate_parts'
// operations in each lane, so the bits of spheres_clump (a lone sphere at its origin gets +0, as
// there: rotate_parts of +0 is +0 for every q). Compiled for AVX2 alone, called only where the
// CPU has it.
__attribute__((target("avx2"), flatten)) static void spheres_clump_quad_avx2(const Model& m, State& s, size_t c) {
  const Vec3* centre[4];
  int first[4], count[4], most = 0;
  Lanes4 qw, qx, qy, qz;
  for (size_t l = 0; l < 4; ++l) {
    const ClumpType& type = m.types[static_cast<size_t>(s.clump_type[c + l])];
    centre[l] = type.shape.centres.data();
    first[l] = s.clump_first_sphere[c + l];
    count[l] = static_cast<int>(type.shape.centres.size());
    most = std::max(most, count[l]);
    const Quat& q = s.quat[c + l];
    qw[l] = q.w, qx[l] = q.x, qy[l] = q.y, qz[l] = q.z;
  }
  for (int k = 0; k < most; ++k) {
    Lanes4 vx, vy, vz;
    for (size_t l = 0; l < 4; ++l) {
      const Vec3& a = centre[l][std::min(k, count[l] - 1)];
      vx[l] = a.x, vy[l] = a.y, vz[l] = a.z;
    }
    rotate_parts(qw, qx, qy, qz, vx, vy, vz);
    for (size_t l = 0; l < 4; ++l) {
      if (k >= count[l]) continue;
      const Vec3 off{vx[l], vy[l], vz[l]};
      s.sphere_offset[first[l] + k] = off;
      s.sphere_pos[first[l] + k] = s.pos[c + l] + off;
    }
  }
}

void spheres_clumps(const Model& m, State& s, size_t c0, size_t c1) {
  if (c1 - c0 == 8) {  // (eight in AVX-512 lanes measured no faster than two quads: session 26)
    spheres_clumps(m, s, c0, c0 + 4);
    spheres_clumps(m, s, c0 + 4, c1);
    return;
  }
  if (c1 - c0 == 4 && cpu_has_avx2()) return spheres_clump_quad_avx2(m, s, c0);
  for (size_t c = c0; c < c1; ++c) spheres_clump(m, s, c);
}

namespace {
// A plain sphere: its type's one sphere sits at the centre (+0 in every bit) and its inertia is
// isotropic. Its offset is then +-0 whenever a step reads it (add_clump rotates +0, and
// spheres_clump, which prepare runs, writes +0), so contact_load takes its lone-sphere branch;
// no body forces: the load is gravity and the sphere's contact force alone.
inline bool plain_spheres(const Model& m, const State& s, size_t c0, size_t c1, const ClumpType** t) {
  if (!m.body_forces.empty()) return false;
  for (size_t c = c0; c < c1; ++c) {
    const ClumpType& ty = m.types[static_cast<size_t>(s.clump_type[c])];
    if (!ty.plain_sphere()) return false;
    t[c - c0] = &ty;
  }
  return true;
}

// contact_load of a plain sphere (its lone-sphere branch, forces.h lone_sphere_load)
inline ClumpLoad plain_sphere_load(const KickConsts& k, const State& s, size_t c, size_t i) {
  return lone_sphere_load(s.clump_contact[c].mass, k.gravity, s.sphere_force[i], s.sphere_torque[i]);
}
}  // namespace

bool first_half_plain_spheres(const Model& m, State& s, size_t c0, size_t c1) {
  const ClumpType* t[4];
  if (c1 - c0 > 4 || !plain_spheres(m, s, c0, c1, t)) return false;
  const KickConsts k(m);
  for (size_t c = c0; c < c1; ++c) {
    const ClumpType& ty = *t[c - c0];
    const size_t i = static_cast<size_t>(s.clump_first_sphere[c]);
    kick_drift_by(k, s, c, ty, plain_sphere_load(k, s, c, i));
    s.omega[c] = ty.inv_inertia.x * s.angmom[c];  // first_half_clump's sphere branch
    s.sphere_offset[i] = Vec3{};                  // spheres_clump's lone branch
    s.sphere_pos[i] = s.pos[c] + Vec3{};
  }
  return true;
}

bool second_half_plain_spheres(const Model& m, State& s, size_t c0, size_t c1) {
  const ClumpType* t[4];
  if (c1 - c0 > 4 || !plain_spheres(m, s, c0, c1, t)) return false;
  const bool stores = stores_clump_load(m);
  const KickConsts k(m);
  for (size_t c = c0; c < c1; ++c) {
    const ClumpType& ty = *t[c - c0];
    const ClumpLoad L = plain_sphere_load(k, s, c, static_cast<size_t>(s.clump_first_sphere[c]));  // reduce_clump's
    if (stores) {  // for the first half-kick's kick_load (a block with a multi-sphere clump)
      s.force[c] = L.force;
      s.torque[c] = L.torque;
    }
    kick_by(k.h, s, c, ty, L);
    s.omega[c] = ty.inv_inertia.x * s.angmom[c];  // omega_of, isotropic
  }
  return true;
}

void first_half_clumps(const Model& m, State& s, size_t c0, size_t c1) {
  if (c1 - c0 == 4) {
    first_half_clump_quad(m, s, c0);
    return;
  }
  size_t c = c0;
  for (; c + 1 < c1; c += 2) first_half_clump_pair(m, s, c);
  if (c < c1) first_half_clump(m, s, c);
}

void integrate_first_half(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t p = 0; p < (nc + 3) / 4; ++p) first_half_clumps(m, s, 4 * p, std::min(4 * p + 4, nc));
}

void integrate_second_half(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) second_half_clump(m, s, c, kick_load(m, s, c));
  s.time += m.stepping.dt;
  ++s.step;
}

void update_spheres(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) spheres_clump(m, s, c);
}

}  // namespace spreadlab
