// Viscous damping from the coefficient of restitution, as EDEM and Tsuji et al. (1992):
// c = -2 sqrt(5/6) beta sqrt(S m*), beta = ln(e)/sqrt(ln(e)^2 + pi^2). With the Hertz spring
// (S_n = 2 E* sqrt(R* d)) this gives a velocity-independent restitution equal to e (checked in
// tests/contact: within 2 % for e = 0.3, 0.64, 0.9; the damping force may turn tensile at the
// very end of an impact, as in the original model).
#include "engine/contact/kernels.h"

namespace spreadlab::contact::kernels {

double viscoelastic_damping(const PairParams& p, double stiffness, double mstar) {
  return viscoelastic_damping_inline(p, stiffness, mstar);
}

double no_damping(const PairParams&, double, double) { return 0.0; }

}  // namespace spreadlab::contact::kernels
