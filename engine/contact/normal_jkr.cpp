// JKR cohesive normal force (physics.md section 4). The bond forms on touch (d = 0) and breaks
// only when the overlap falls below the critical negative overlap of displacement control;
// in between the force follows the JKR curve, tensile down to -5/9 of the pull-off force at
// break, with the largest tensile force 3 pi gamma R* on the way (pull-off, load control).
// Coulomb and tangential stiffness use the JKR force with the adhesion added back
// (F_JKR + 2 * 3 pi gamma R*), as LAMMPS's granular jkr and Thornton's model do (our choice
// for EDEM's unpublished detail); the tangential stiffness uses the JKR contact radius a.
// The body is jkr_normal_inline in kernels.h (shared with evaluate.h's fast path); the contact
// radius is found by Newton warm-started from the previous step's radius (History::aux).
#include "engine/contact/kernels.h"

namespace spreadlab::contact::kernels {

Normal jkr_normal(const PairParams& p, const Geom& g, History& h) { return jkr_normal_inline(p, g, h); }

}  // namespace spreadlab::contact::kernels
