// The lanes' functions for one target, included by kernels_lanes.h once per target namespace
// with SPREADLAB_LANES_TARGET (the target attribute's string) and SPREADLAB_LANES_AVX512 (1:
// the V8 helpers too) defined. Every function is a template over the vector type V (V4 or V8),
// compiled for that target; no other file includes this one.

#define SPREADLAB_LANES __attribute__((target(SPREADLAB_LANES_TARGET), always_inline)) inline

SPREADLAB_LANES V4 sqrt_lanes(V4 x) { return reinterpret_cast<V4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x))); }
SPREADLAB_LANES V4 abs_lanes(V4 x) {  // clears the sign bit, as std::abs
  return reinterpret_cast<V4>(_mm256_andnot_pd(_mm256_set1_pd(-0.0), reinterpret_cast<__m256d>(x)));
}
SPREADLAB_LANES bool all_lanes(M4 m) { return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) == 0xF; }
#if SPREADLAB_LANES_AVX512
SPREADLAB_LANES V8 sqrt_lanes(V8 x) {  // (masked with every lane set: _mm512_sqrt_pd trips a GCC 12 warning)
  const __m512d v = reinterpret_cast<__m512d>(x);
  return reinterpret_cast<V8>(_mm512_mask_sqrt_pd(v, 0xFF, v));
}
SPREADLAB_LANES V8 abs_lanes(V8 x) {  // (not by _mm512_set1_pd(-0.0): GCC 12 warns in it)
  constexpr long long k = 0x7fffffffffffffffLL;
  return reinterpret_cast<V8>(reinterpret_cast<M8>(x) & M8{k, k, k, k, k, k, k, k});
}
SPREADLAB_LANES bool all_lanes(M8 m) { return _mm512_movepi64_mask(reinterpret_cast<__m512i>(m)) == 0xFF; }
#endif

template <class V, class M>
SPREADLAB_LANES V sel(M m, V a, V b) { return m ? a : b; }
template <class V>
SPREADLAB_LANES V bcast(double x) {
  if constexpr (kLanes<V> == 4) return V{x, x, x, x};
  else return V{x, x, x, x, x, x, x, x};
}
// {f(0), f(1), .. f(N - 1)}: lanes gathered from N scalars, built in registers
template <class V, class F>
SPREADLAB_LANES V gather(F f) {
  if constexpr (kLanes<V> == 4) return V{f(0), f(1), f(2), f(3)};
  else return V{f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)};
}
// the same for a Vec3-like f(l) (with x, y, z)
template <class V, class F>
SPREADLAB_LANES X3<V> gather3(F f) {
  if constexpr (kLanes<V> == 4) {
    return {V{f(0).x, f(1).x, f(2).x, f(3).x}, V{f(0).y, f(1).y, f(2).y, f(3).y}, V{f(0).z, f(1).z, f(2).z, f(3).z}};
  } else {
    return {V{f(0).x, f(1).x, f(2).x, f(3).x, f(4).x, f(5).x, f(6).x, f(7).x},
            V{f(0).y, f(1).y, f(2).y, f(3).y, f(4).y, f(5).y, f(6).y, f(7).y},
            V{f(0).z, f(1).z, f(2).z, f(3).z, f(4).z, f(5).z, f(6).z, f(7).z}};
  }
}
template <class V>
SPREADLAB_LANES X3<V> add(const X3<V>& a, const X3<V>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class V>
SPREADLAB_LANES X3<V> sub(const X3<V>& a, const X3<V>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class V>
SPREADLAB_LANES X3<V> mul(const X3<V>& a, V s) { return {a.x * s, a.y * s, a.z * s}; }  // Vec3 * s
template <class V>
SPREADLAB_LANES V dot(const X3<V>& a, const X3<V>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class V>
SPREADLAB_LANES X3<V> cross(const X3<V>& a, const X3<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class V, class M>
SPREADLAB_LANES X3<V> sel(M m, const X3<V>& a, const X3<V>& b) {
  return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

template <class V>
SPREADLAB_LANES V viscoelastic_damping(V beta, V stiffness, V mstar) {
  return -2.0 * std::sqrt(5.0 / 6.0) * beta * sqrt_lanes(stiffness * mstar);  // kernels.h
}

// sqrt(contact radius) by jkr.h's sqrt_contact_radius_warm_inv from s_prev, lanes `ok` only
// (a lane whose warm start the scalar code would reject is cleared from ok).
template <class V, class M>
SPREADLAB_LANES V jkr_sqrt_radius(V d, V inv_R, V c, V s_prev, M& ok) {
  const V p3 = s_prev * s_prev * s_prev;
  const V dg0 = 4.0 * p3 * inv_R - c;
  const V g0 = p3 * s_prev * inv_R - c * s_prev - d;
  const V step0 = g0 / dg0;
  const V s1 = s_prev - step0;
  ok &= (s_prev > 0) & (dg0 > 0) & (s1 > 0.5 * s_prev) & (s1 < 2.0 * s_prev);
  V s = s1;
  M done = ~ok | (abs_lanes(step0) <= 1e-13 * s1);  // the warm step was small enough: s1
  for (int it = 0; it < 60 && !all_lanes(done); ++it) {  // sqrt_radius_newton_inv from s1
    const V s3 = s * s * s;
    const V g = s3 * s * inv_R - c * s - d;
    const V dg = 4.0 * s3 * inv_R - c;
    const M stop = dg <= 0;  // that lane's loop breaks before its update
    const M go = ~done & ~stop;
    done |= stop;
    const V step = g / dg;
    const V sn = s - step;
    s = sel(go, sn, s);
    done |= go & (abs_lanes(step) <= 1e-13 * sn);
  }
  return s;
}

template <class V>
SPREADLAB_LANES void jkr_visco_mindlin(const PairLanesIn<V>& in, PairLanesOut<V>& out) {
  using M = MaskOf<V>;
  M ok = in.ok;
  // geometry (pair_row)
  const V dist = sqrt_lanes(in.dist2);
  const X3<V> n = mul(in.d, 1.0 / dist);
  const V sum = in.ri + in.rj;
  const V overlap = sum - dist;
  const V Rstar = in.ri * in.rj / sum;
  // A stretched bond (overlap < 0) is taken where it clearly holds: overlap^3 >= (1 - 1e-6)
  // d_c^3, d_c = critical_overlap(R*) = C R*^(1/3) and jkr_break3 = C^3 (the margin is far
  // beyond either side's rounding, ~1e-14); nearer its break the scalar path decides, as it
  // does for every lane with jkr_break3 not derived (0)
  ok &= (overlap >= 0) | (overlap * overlap * overlap >= (1.0 - 1e-6) * in.jkr_break3 * Rstar);
  const X3<V> li = mul(n, -(in.ri - 0.5 * overlap));
  const X3<V> lj = mul(n, in.rj - 0.5 * overlap);
  const X3<V> vi = add(in.vel_i, cross(in.omega_i, add(in.off_i, li)));
  const X3<V> vj = add(in.vel_j, cross(in.omega_j, add(in.off_j, lj)));
  const X3<V> vr = sub(vi, vj);
  const V vn = dot(vr, n);
  const X3<V> vt = sub(vr, mul(n, vn));
  const V mstar = in.mass_i * in.mass_j / (in.mass_i + in.mass_j);
  // JKR (kernels.h jkr_normal_inline, bonded, compressed or a stretched bond that holds)
  const V inv_R = 1.0 / Rstar;
  const V s = jkr_sqrt_radius(overlap, inv_R, in.jkr_c, in.aux, ok);
  const V a = s * s;
  const V sn = 2.0 * in.Estar * a;
  const V fn = (4.0 / 3.0) * in.Estar * a * a * a * inv_R - in.jkr_k * a * s;
  const V fn_friction = abs_lanes(fn + 2.0 * (3.0 * std::numbers::pi * in.gamma * Rstar));
  // damping (evaluate_fast)
  const V fd = -viscoelastic_damping(in.beta, sn, mstar) * vn;
  // Mindlin (kernels.h mindlin_tangential_inline)
  X3<V> d = in.tangential;
  const V mag2 = dot(d, d);
  {
    const X3<V> p = sub(d, mul(n, dot(d, n)));
    const V m2 = dot(p, p);
    d = sel(mag2 > 0, sel(m2 > 0, mul(p, sqrt_lanes(mag2 / m2)), p), d);
  }
  d = add(d, mul(vt, bcast<V>(in.dt)));
  const V st = 8.0 * in.Gstar * a;
  const V ct = viscoelastic_damping(in.beta, st, mstar);
  X3<V> f = sub(mul(d, -st), mul(vt, ct));
  const V fmax = in.mu * fn_friction;
  const V f2 = dot(f, f);
  {
    const M slide = f2 > fmax * fmax;
    const X3<V> fs = mul(f, sel(f2 > 0, fmax / sqrt_lanes(f2), bcast<V>(0.0)));
    const X3<V> ds = sel(st > 0, mul(add(fs, mul(vt, ct)), -(1.0 / st)), X3<V>{});
    f = sel(slide, fs, f);
    d = sel(slide, ds, d);
  }
  // F = (fn + fd + 0) n + ft; the torque on i cross(li, F) + M, M = 0
  const V fsum = fn + fd + 0.0;
  out.F = add(mul(n, fsum), f);
  const X3<V> zero{};
  out.torque_i = add(cross(li, out.F), zero);
  out.torque_j = sub(cross(lj, X3<V>{-out.F.x, -out.F.y, -out.F.z}), zero);
  out.tangential = d;
  out.sqrt_a = s;
  out.ok = ok;
}

// The contacts src names, kLanes<V> at a time (a short last group repeats its first lane). src
// (forces.cpp's rows, the test) gives, per lane l of the group it set up with group(q0, lanes,
// N) (N = kLanes<V>):
// d(l), dist2(l), ri(l), rj(l), vel_i(l), omega_i(l), off_i(l), vel_j(l), omega_j(l), off_j(l),
// mass_i(l), mass_j(l), params(l) (PairParams), hist(l) (History), eligible(l) (the caller's
// part of `ok`), and dt(), size(); it takes each lane's result by result(l, out) (lane l of
// out; a lane not out.ok is to be redone by the scalar path). Inlined into its caller, which is
// compiled for this target (forces.cpp pair_rows_lanes); src's functions, compiled for the base
// target, are inlined into it.
template <class V, class Src>
SPREADLAB_LANES void run_groups(Src& src) {
  constexpr int N = kLanes<V>;
  using M = MaskOf<V>;
  const size_t n = src.size();
  for (size_t q0 = 0; q0 < n; q0 += N) {
    const int lanes = static_cast<int>(n - q0 < size_t(N) ? n - q0 : size_t(N));
    src.group(q0, lanes, N);
    PairLanesIn<V> in;
    in.d = gather3<V>([&](int l) { return src.d(l); });
    in.dist2 = gather<V>([&](int l) { return src.dist2(l); });
    in.ri = gather<V>([&](int l) { return src.ri(l); });
    in.rj = gather<V>([&](int l) { return src.rj(l); });
    in.vel_i = gather3<V>([&](int l) { return src.vel_i(l); });
    in.omega_i = gather3<V>([&](int l) { return src.omega_i(l); });
    in.off_i = gather3<V>([&](int l) { return src.off_i(l); });
    in.vel_j = gather3<V>([&](int l) { return src.vel_j(l); });
    in.omega_j = gather3<V>([&](int l) { return src.omega_j(l); });
    in.off_j = gather3<V>([&](int l) { return src.off_j(l); });
    in.mass_i = gather<V>([&](int l) { return src.mass_i(l); });
    in.mass_j = gather<V>([&](int l) { return src.mass_j(l); });
    in.Estar = gather<V>([&](int l) { return src.params(l).Estar; });
    in.Gstar = gather<V>([&](int l) { return src.params(l).Gstar; });
    in.beta = gather<V>([&](int l) { return src.params(l).beta; });
    in.mu = gather<V>([&](int l) { return src.params(l).mu; });
    in.gamma = gather<V>([&](int l) { return src.params(l).gamma; });
    in.jkr_c = gather<V>([&](int l) { return src.params(l).jkr_c; });
    in.jkr_k = gather<V>([&](int l) { return src.params(l).jkr_k; });
    in.jkr_break3 = gather<V>([&](int l) { return src.params(l).jkr_break3; });
    in.tangential = gather3<V>([&](int l) { return src.hist(l).tangential; });
    in.aux = gather<V>([&](int l) { return static_cast<double>(src.hist(l).aux); });
    M ok{};
    for (int l = 0; l < N; ++l) ok[l] = l < lanes && src.eligible(l) ? -1 : 0;  // (N: unrolled, lanes in registers)
    in.ok = ok;
    in.dt = src.dt();
    PairLanesOut<V> out;
    jkr_visco_mindlin(in, out);
    for (int l = 0; l < lanes; ++l) src.result(l, out);
  }
}

#undef SPREADLAB_LANES
