// The sphere-sphere contact of the fast law jkr + viscoelastic_e + mindlin (no rolling, no
// extras) for four contacts at once, in the four lanes of an AVX2 vector: the geometry from the
// two spheres' positions and motions (engine/core/pair_geom.h), the JKR contact radius by the
// warm-started Newton iteration (jkr.h), the EDEM damping and the Mindlin spring with its
// Coulomb limit (kernels.h). Each lane performs the scalar code's operations in the scalar
// code's order (IEEE operations are exact per lane, and -ffp-contract=off keeps them unfused),
// so a lane gets the scalar path's bits; branches become selects of both sides, and the Newton
// iteration runs until every lane has stopped where the scalar loop would (a stopped lane is
// frozen). Test: tests/core/test_pair_lanes.cpp (random contacts against
// contact::evaluate_fast, bit for bit).
//
// Only the common case runs in the lanes: a bonded JKR contact at overlap >= 0 with a warm
// start that the scalar code accepts (aux > 0, g' > 0, the first step within a factor 2) and
// derived jkr_c, jkr_k. Any other lane (a new contact, a stretched bond at negative overlap
// that may break, a cold start, gamma = 0) is reported not `ok` and the caller evaluates it by
// the scalar path. Every function here is compiled for AVX2 and may be called only where the
// CPU has it (engine/core/integrate.h cpu_has_avx2); SPREADLAB_AVX2 marks them.
#pragma once
#include <immintrin.h>

#include <numbers>

namespace spreadlab::contact::lanes {

using V4 = double __attribute__((vector_size(32)));
using M4 = decltype(V4{} > V4{});  // a comparison's lanes: -1 true, 0 false

#define SPREADLAB_AVX2 __attribute__((target("avx2"), always_inline)) inline

SPREADLAB_AVX2 V4 sqrt4(V4 x) { return reinterpret_cast<V4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x))); }
SPREADLAB_AVX2 V4 abs4(V4 x) {  // clears the sign bit, as std::abs
  return reinterpret_cast<V4>(_mm256_andnot_pd(_mm256_set1_pd(-0.0), reinterpret_cast<__m256d>(x)));
}
SPREADLAB_AVX2 V4 sel(M4 m, V4 a, V4 b) { return m ? a : b; }
SPREADLAB_AVX2 bool all4(M4 m) { return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) == 0xF; }
SPREADLAB_AVX2 V4 bcast(double x) { return V4{x, x, x, x}; }

struct V4x3 {
  V4 x, y, z;
};
// {f(0), f(1), f(2), f(3)}: lanes gathered from four scalars (f(l): a double, or a Vec3-like
// with x, y, z), built in registers
template <class F>
SPREADLAB_AVX2 V4 gather4(F f) { return V4{f(0), f(1), f(2), f(3)}; }
template <class F>
SPREADLAB_AVX2 V4x3 gather4x3(F f) {
  return {V4{f(0).x, f(1).x, f(2).x, f(3).x}, V4{f(0).y, f(1).y, f(2).y, f(3).y}, V4{f(0).z, f(1).z, f(2).z, f(3).z}};
}
SPREADLAB_AVX2 V4x3 add(const V4x3& a, const V4x3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
SPREADLAB_AVX2 V4x3 sub(const V4x3& a, const V4x3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
SPREADLAB_AVX2 V4x3 mul(const V4x3& a, V4 s) { return {a.x * s, a.y * s, a.z * s}; }  // Vec3 * s
SPREADLAB_AVX2 V4 dot(const V4x3& a, const V4x3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SPREADLAB_AVX2 V4x3 cross(const V4x3& a, const V4x3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
SPREADLAB_AVX2 V4x3 sel(M4 m, const V4x3& a, const V4x3& b) { return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)}; }

// One lane per contact between sphere i (the row's) and sphere j (the entry's partner).
struct PairLanesIn {
  V4x3 d;                        // m, pos_i - pos_j (minimum image in y)
  V4 dist2, ri, rj;              // m^2, m, m
  V4x3 vel_i, omega_i, off_i;    // the clumps' velocity (m/s), angular velocity (rad/s), and the
  V4x3 vel_j, omega_j, off_j;    //   sphere's offset from its clump's centre (m)
  V4 mass_i, mass_j;             // kg, the clumps' masses
  V4 Estar, Gstar, beta, mu, gamma, jkr_c, jkr_k;  // the pair's parameters (PairParams)
  V4x3 tangential;               // m, History::tangential
  V4 aux;                        // m^1/2, History::aux (the float, widened)
  M4 ok;                         // lanes the caller found eligible so far: bonded, params derived
  double dt = 0;                 // s
};

struct PairLanesOut {
  V4x3 F;           // N, force on i
  V4x3 torque_i;    // N m, cross(li, F) + 0: what pair_row adds to sphere i's torque
  V4x3 torque_j;    // N m, cross(lj, -F) - 0: the torque on j that the gather adds
  V4x3 tangential;  // m, the new History::tangential
  V4 sqrt_a;        // m^1/2, the new History::aux before its rounding to float
  M4 ok;            // lanes whose result is the scalar path's; the others are to be redone
};

SPREADLAB_AVX2 V4 viscoelastic_damping4(V4 beta, V4 stiffness, V4 mstar) {
  return -2.0 * std::sqrt(5.0 / 6.0) * beta * sqrt4(stiffness * mstar);  // kernels.h
}

// sqrt(contact radius) by jkr.h's sqrt_contact_radius_warm_inv from s_prev, lanes `ok` only
// (a lane whose warm start the scalar code would reject is cleared from ok).
SPREADLAB_AVX2 V4 jkr_sqrt_radius4(V4 d, V4 inv_R, V4 c, V4 s_prev, M4& ok) {
  const V4 p3 = s_prev * s_prev * s_prev;
  const V4 dg0 = 4.0 * p3 * inv_R - c;
  const V4 g0 = p3 * s_prev * inv_R - c * s_prev - d;
  const V4 step0 = g0 / dg0;
  const V4 s1 = s_prev - step0;
  ok &= (s_prev > 0) & (dg0 > 0) & (s1 > 0.5 * s_prev) & (s1 < 2.0 * s_prev);
  V4 s = s1;
  M4 done = ~ok | (abs4(step0) <= 1e-13 * s1);  // the warm step was small enough: s1
  for (int it = 0; it < 60 && !all4(done); ++it) {  // sqrt_radius_newton_inv from s1
    const V4 s3 = s * s * s;
    const V4 g = s3 * s * inv_R - c * s - d;
    const V4 dg = 4.0 * s3 * inv_R - c;
    const M4 stop = dg <= 0;  // that lane's loop breaks before its update
    const M4 go = ~done & ~stop;
    done |= stop;
    const V4 step = g / dg;
    const V4 sn = s - step;
    s = sel(go, sn, s);
    done |= go & (abs4(step) <= 1e-13 * sn);
  }
  return s;
}

SPREADLAB_AVX2 void jkr_visco_mindlin4(const PairLanesIn& in, PairLanesOut& out) {
  M4 ok = in.ok;
  // geometry (pair_row)
  const V4 dist = sqrt4(in.dist2);
  const V4x3 n = mul(in.d, 1.0 / dist);
  const V4 sum = in.ri + in.rj;
  const V4 overlap = sum - dist;
  ok &= overlap >= 0;  // at negative overlap a bond may break (critical_overlap): the scalar path
  const V4x3 li = mul(n, -(in.ri - 0.5 * overlap));
  const V4x3 lj = mul(n, in.rj - 0.5 * overlap);
  const V4x3 vi = add(in.vel_i, cross(in.omega_i, add(in.off_i, li)));
  const V4x3 vj = add(in.vel_j, cross(in.omega_j, add(in.off_j, lj)));
  const V4x3 vr = sub(vi, vj);
  const V4 vn = dot(vr, n);
  const V4x3 vt = sub(vr, mul(n, vn));
  const V4 Rstar = in.ri * in.rj / sum;
  const V4 mstar = in.mass_i * in.mass_j / (in.mass_i + in.mass_j);
  // JKR (kernels.h jkr_normal_inline, bonded, overlap >= 0)
  const V4 inv_R = 1.0 / Rstar;
  const V4 s = jkr_sqrt_radius4(overlap, inv_R, in.jkr_c, in.aux, ok);
  const V4 a = s * s;
  const V4 sn = 2.0 * in.Estar * a;
  const V4 fn = (4.0 / 3.0) * in.Estar * a * a * a * inv_R - in.jkr_k * a * s;
  const V4 fn_friction = abs4(fn + 2.0 * (3.0 * std::numbers::pi * in.gamma * Rstar));
  // damping (evaluate_fast)
  const V4 fd = -viscoelastic_damping4(in.beta, sn, mstar) * vn;
  // Mindlin (kernels.h mindlin_tangential_inline)
  V4x3 d = in.tangential;
  const V4 mag2 = dot(d, d);
  {
    const V4x3 p = sub(d, mul(n, dot(d, n)));
    const V4 m2 = dot(p, p);
    d = sel(mag2 > 0, sel(m2 > 0, mul(p, sqrt4(mag2 / m2)), p), d);
  }
  d = add(d, mul(vt, bcast(in.dt)));
  const V4 st = 8.0 * in.Gstar * a;
  const V4 ct = viscoelastic_damping4(in.beta, st, mstar);
  V4x3 f = sub(mul(d, -st), mul(vt, ct));
  const V4 fmax = in.mu * fn_friction;
  const V4 f2 = dot(f, f);
  {
    const M4 slide = f2 > fmax * fmax;
    const V4x3 fs = mul(f, sel(f2 > 0, fmax / sqrt4(f2), bcast(0.0)));
    const V4x3 ds = sel(st > 0, mul(add(fs, mul(vt, ct)), -(1.0 / st)), V4x3{});
    f = sel(slide, fs, f);
    d = sel(slide, ds, d);
  }
  // F = (fn + fd + 0) n + ft; the torque on i cross(li, F) + M, M = 0
  const V4 fsum = fn + fd + 0.0;
  out.F = add(mul(n, fsum), f);
  const V4x3 zero{};
  out.torque_i = add(cross(li, out.F), zero);
  out.torque_j = sub(cross(lj, V4x3{-out.F.x, -out.F.y, -out.F.z}), zero);
  out.tangential = d;
  out.sqrt_a = s;
  out.ok = ok;
}

}  // namespace spreadlab::contact::lanes
