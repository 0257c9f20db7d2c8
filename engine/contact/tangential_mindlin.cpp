// Mindlin no-slip tangential force with Coulomb limit (physics.md section 3):
// F_t = -S_t d_t - c(S_t) v_t, S_t = 8 G* a, with d_t the accumulated tangential displacement,
// rotated each step into the current tangent plane (magnitude kept, as the contact turns).
// On sliding (|F_t| > mu F_n) the force is put on the Coulomb cone and d_t scaled back so that
// the spring alone matches it, d_t = -(F_t + c v_t) / S_t (as LAMMPS GRANULAR).
#include <cmath>

#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

Vec3 mindlin_tangential(const PairParams& p, const Geom& g, const Normal& nm, DampingFn damping,
                        History& h) {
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

Vec3 no_tangential(const PairParams&, const Geom&, const Normal&, DampingFn, History& h) {
  h.tangential = {};
  return {};
}

}  // namespace spreadlab::contact::kernels
