// Hertz normal force (physics.md section 3): F_n = (4/3) E* sqrt(R*) d^(3/2), S_n = 2 E* sqrt(R* d).
#include <cmath>

#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

Normal hertz_normal(const PairParams& p, const Geom& g, History&) {
  Normal out;
  if (g.overlap <= 0) return out;
  out.active = true;
  out.a = std::sqrt(g.Rstar * g.overlap);        // contact radius
  out.sn = 2.0 * p.Estar * out.a;                  // dF/dd
  out.fn = (4.0 / 3.0) * p.Estar * out.a * g.overlap;
  out.fn_friction = out.fn;
  return out;
}

}  // namespace spreadlab::contact::kernels
