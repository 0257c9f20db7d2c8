// Rolling resistance (physics.md section 8.1), acting on the rolling part of the relative
// angular velocity (the twisting part along n is left free). Rr is the rolling radius (R*).
// - cdt: constant directional torque (EDEM "type A"): M = -mu_r F_n Rr w/|w|. Simple, but it
//   chatters at rest (the torque flips sign each step); use epsd for static heaps.
// - epsd: elastic-plastic spring-dashpot (Ai, Chen, Rotter, Ooi 2011, "type C"): a rolling
//   spring k_r = 2.25 S_n mu_r^2 Rr^2 on the relative rotation, limited to mu_r Rr F_n, plus a
//   viscous part -eta_r 2 sqrt(I_r k_r) w while the spring is below the limit, with I_r taken
//   as (7/5) m* Rr^2 (a sphere about its contact point). Stable at rest.
#include <cmath>

#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

namespace {
Vec3 rolling_part(const Geom& g) { return g.w_rel - dot(g.w_rel, g.n) * g.n; }
}  // namespace

Vec3 no_rolling(const PairParams&, const Geom&, const Normal&, double, Vec3&) { return {}; }

Vec3 cdt_rolling(const PairParams& p, const Geom& g, const Normal& nm, double Rr, Vec3&) {
  const Vec3 w = rolling_part(g);
  const double wn = norm(w);
  if (wn <= 1e-12) return {};
  return (-p.mu_r * nm.fn_friction * Rr / wn) * w;
}

Vec3 epsd_rolling(const PairParams& p, const Geom& g, const Normal& nm, double Rr, Vec3& spring) {
  const Vec3 w = rolling_part(g);
  Vec3 mk = spring;
  const double mag2 = norm2(mk);
  if (mag2 > 0) {  // keep the spring torque in the tangent plane as the contact turns
    mk -= dot(mk, g.n) * g.n;
    const double m2 = norm2(mk);
    if (m2 > 0) mk *= std::sqrt(mag2 / m2);
  }
  const double kr = 2.25 * nm.sn * p.mu_r * p.mu_r * Rr * Rr;
  mk -= (kr * g.dt) * w;
  const double mmax = p.mu_r * Rr * nm.fn_friction;
  const double m2 = norm2(mk);
  Vec3 md;
  if (m2 > mmax * mmax) {
    mk *= (m2 > 0 ? mmax / std::sqrt(m2) : 0.0);  // fully mobilised: no viscous part
  } else {
    const double Ir = 1.4 * g.mstar * Rr * Rr;
    md = (-p.eta_r * 2.0 * std::sqrt(Ir * kr)) * w;
  }
  spring = mk;
  return mk + md;
}

}  // namespace spreadlab::contact::kernels
