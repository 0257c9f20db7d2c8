// Mindlin no-slip tangential force with Coulomb limit (physics.md section 3):
// F_t = -S_t d_t - c(S_t) v_t, S_t = 8 G* a, with d_t the accumulated tangential displacement,
// rotated each step into the current tangent plane (magnitude kept, as the contact turns).
// On sliding (|F_t| > mu F_n) the force is put on the Coulomb cone and d_t scaled back so that
// the spring alone matches it, d_t = -(F_t + c v_t) / S_t (as LAMMPS GRANULAR).
#include "engine/contact/kernels.h"

namespace spreadlab::contact::kernels {

Vec3 mindlin_tangential(const PairParams& p, const Geom& g, const Normal& nm, DampingFn damping,
                        History& h) {
  return mindlin_tangential_inline(p, g, nm, damping, h);
}

Vec3 no_tangential(const PairParams&, const Geom&, const Normal&, DampingFn, History& h) {
  h.tangential = {};
  return {};
}

}  // namespace spreadlab::contact::kernels
