// One contact evaluation: the law's sub-models combined in a fixed order. Used by both the
// sphere-sphere and the sphere-wall force stages so that both follow the same law.
#pragma once
#include "engine/contact/law.h"

namespace spreadlab::contact {

// Computes the force F on sphere i (N) and the rolling torque M on i (N m) of one contact, and
// updates its history. Returns false when nothing acts (then the history is cleared, so a new
// contact starts fresh).
inline bool evaluate(const Law& law, const PairParams& p, const Geom& g, double Rroll,
                     History& h, Vec3& F, Vec3& M) {
  const Normal nm = law.normal(p, g, h);
  double fextra = 0;
  bool extra = false;
  for (const ExtraFn fn : law.extras) {
    double f = 0;
    if (fn(p, g, h, f)) {
      fextra += f;
      extra = true;
    }
  }
  if (!nm.active) {
    const uint32_t bonds = h.bonded;
    h = History{};
    h.bonded = bonds;  // the normal model and the extras own their bond bits
    F = fextra * g.n;
    M = {};
    return extra;
  }
  const double fd = -law.damping(p, nm.sn, g.mstar) * g.vn;
  const Vec3 ft = law.tangential(p, g, nm, law.damping, h);
  F = (nm.fn + fd + fextra) * g.n + ft;
  M = law.rolling ? law.rolling(p, g, nm, Rroll, h) : Vec3{};
  return true;
}

}  // namespace spreadlab::contact
