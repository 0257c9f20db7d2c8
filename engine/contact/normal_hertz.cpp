// Hertz normal force (physics.md section 3): F_n = (4/3) E* sqrt(R*) d^(3/2), S_n = 2 E* sqrt(R* d).
// The body is hertz_normal_inline in kernels.h (shared with evaluate.h's fast path).
#include "engine/contact/kernels.h"

namespace spreadlab::contact::kernels {

Normal hertz_normal(const PairParams& p, const Geom& g, History&) { return hertz_normal_inline(p, g); }

}  // namespace spreadlab::contact::kernels
