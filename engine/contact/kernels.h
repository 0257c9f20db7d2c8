// Inline bodies of the most used sub-model kernels, shared by their registry entries (the
// function-pointer path, normal_hertz.cpp, normal_jkr.cpp, damping_viscoelastic.cpp,
// tangential_mindlin.cpp) and by the devirtualised fast path of evaluate.h, so that both paths
// run the same code and give the same bits. Also declares every registry kernel (laws.def).
#pragma once
#include <cmath>
#include <numbers>

#include "engine/contact/jkr.h"
#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

#define NORMAL(name, fn, doc) Normal fn(const PairParams&, const Geom&, History&);
#define DAMPING(name, fn, doc) double fn(const PairParams&, double, double);
#define TANGENTIAL(name, fn, doc) \
  Vec3 fn(const PairParams&, const Geom&, const Normal&, DampingFn, History&);
#define ROLLING(name, fn, doc) \
  Vec3 fn(const PairParams&, const Geom&, const Normal&, double, Vec3&);
#define EXTRA(name, fn, range, doc)                           \
  bool fn(const PairParams&, const Geom&, History&, double&); \
  double range(const PairParams&, double);
#include "engine/contact/laws.def"
#undef NORMAL
#undef DAMPING
#undef TANGENTIAL
#undef ROLLING
#undef EXTRA

// Hertz: F_n = (4/3) E* sqrt(R*) d^(3/2), S_n = 2 E* sqrt(R* d).
inline Normal hertz_normal_inline(const PairParams& p, const Geom& g) {
  Normal out;
  if (g.overlap <= 0) return out;
  out.active = true;
  out.a = std::sqrt(g.Rstar * g.overlap);  // contact radius
  out.sn = 2.0 * p.Estar * out.a;          // dF/dd
  out.fn = (4.0 / 3.0) * p.Estar * out.a * g.overlap;
  out.fn_friction = out.fn;
  return out;
}

// JKR (see normal_jkr.cpp). The contact radius is warm-started from the value the contact had
// at the previous step (History::aux).
inline Normal jkr_normal_inline(const PairParams& p, const Geom& g, History& h) {
  if (p.gamma <= 0) return hertz_normal_inline(p, g);
  Normal out;
  if (!(h.bonded & 1u)) {
    if (g.overlap <= 0) return out;  // not touching, no bond
    h.bonded |= 1u;                  // bond forms on touch
    h.aux = 0;
  } else if (g.overlap < 0 && g.overlap < jkr::critical_overlap(g.Rstar, p.gamma, p.Estar)) {
    h.bonded &= ~1u;                 // bond breaks
    return out;
  }
  out.active = true;
  const double c = p.jkr_c > 0 ? p.jkr_c : jkr::c_coeff(p.gamma, p.Estar);
  const double inv_R = 1.0 / g.Rstar;  // the one division of the inversion (jkr.h)
  const double s = jkr::sqrt_contact_radius_warm_inv(g.overlap, g.Rstar, inv_R, c, h.aux);
  h.aux = static_cast<float>(s);
  out.a = s * s;
  out.sn = 2.0 * p.Estar * out.a;
  const double k = p.jkr_k > 0 ? p.jkr_k : 4.0 * std::sqrt(std::numbers::pi * p.gamma * p.Estar);
  out.fn = (4.0 / 3.0) * p.Estar * out.a * out.a * out.a * inv_R - k * out.a * s;  // jkr::force
  out.fn_friction = std::abs(out.fn + 2.0 * jkr::pull_off_force(g.Rstar, p.gamma));
  return out;
}

// EDEM/Tsuji viscous damping coefficient.
inline double viscoelastic_damping_inline(const PairParams& p, double stiffness, double mstar) {
  return -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(stiffness * mstar);
}

// Mindlin no-slip tangential force with Coulomb limit (see tangential_mindlin.cpp).
template <class Damping>
inline Vec3 mindlin_tangential_inline(const PairParams& p, const Geom& g, const Normal& nm,
                                      Damping damping, History& h) {
  Vec3 d = h.tangential;
  const double mag2 = norm2(d);
  if (mag2 > 0) {
    d -= dot(d, g.n) * g.n;
    const double m2 = norm2(d);
    if (m2 > 0) d *= std::sqrt(mag2 / m2);
  }
  d += g.vt * g.dt;
  const double st = 8.0 * p.Gstar * nm.a;
  const double ct = damping(p, st, g.mstar);
  Vec3 f = -st * d - ct * g.vt;
  const double fmax = p.mu * nm.fn_friction;
  const double f2 = norm2(f);
  if (f2 > fmax * fmax) {
    f *= (f2 > 0 ? fmax / std::sqrt(f2) : 0.0);
    d = st > 0 ? -(1.0 / st) * (f + ct * g.vt) : Vec3{};
  }
  h.tangential = d;
  return f;
}

}  // namespace spreadlab::contact::kernels
