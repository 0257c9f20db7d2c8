// JKR cohesive normal force (physics.md section 4). The bond forms on touch (d = 0) and breaks
// only when the overlap falls below the critical negative overlap of displacement control;
// in between the force follows the JKR curve, tensile down to -5/9 of the pull-off force at
// break, with the largest tensile force 3 pi gamma R* on the way (pull-off, load control).
// Coulomb and tangential stiffness use the JKR force with the adhesion added back
// (F_JKR + 2 * 3 pi gamma R*), as LAMMPS's granular jkr and Thornton's model do (our choice
// for EDEM's unpublished detail); the tangential stiffness uses the JKR contact radius a.
#include <cmath>

#include "engine/contact/jkr.h"
#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

Normal hertz_normal(const PairParams& p, const Geom& g, History& h);

Normal jkr_normal(const PairParams& p, const Geom& g, History& h) {
  if (p.gamma <= 0) return hertz_normal(p, g, h);
  Normal out;
  if (!(h.bonded & 1u)) {
    if (g.overlap <= 0) return out;  // not touching, no bond
    h.bonded |= 1u;                  // bond forms on touch
  } else if (g.overlap < 0 && g.overlap < jkr::critical_overlap(g.Rstar, p.gamma, p.Estar)) {
    h.bonded &= ~1u;                 // bond breaks
    return out;
  }
  out.active = true;
  out.a = jkr::contact_radius(g.overlap, g.Rstar, p.gamma, p.Estar);
  out.sn = 2.0 * p.Estar * out.a;
  out.fn = jkr::force(out.a, g.Rstar, p.gamma, p.Estar);
  out.fn_friction = std::abs(out.fn + 2.0 * jkr::pull_off_force(g.Rstar, p.gamma));
  return out;
}

}  // namespace spreadlab::contact::kernels
