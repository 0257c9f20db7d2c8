// One contact evaluation: the law's sub-models combined in a fixed order. Used by both the
// sphere-sphere and the sphere-wall force stages so that both follow the same law.
//
// Two paths with the same result bit for bit: evaluate() calls the law's kernels through their
// function pointers (any combination in laws.def); evaluate_fast<K>() is the devirtualised,
// inlined path for the common combinations, chosen once per force stage by fast_kind().
#pragma once
#include "engine/contact/kernels.h"
#include "engine/contact/law.h"

namespace spreadlab::contact {

// Computes the force F on sphere i (N) and the rolling torque M on i (N m) of one contact, and
// updates its history and rolling spring (`roll`: the contact's stored spring, N m; null = a
// spring that lasts this call only, for laws without a rolling model). Returns false when
// nothing acts (then the history and spring are cleared, so a new contact starts fresh).
inline bool evaluate(const Law& law, const PairParams& p, const Geom& g, double Rroll,
                     History& h, Vec3& F, Vec3& M, Vec3* roll = nullptr) {
  Vec3 scratch;
  Vec3& spring = roll ? *roll : scratch;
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
    spring = {};
    F = fextra * g.n;
    M = {};
    return extra;
  }
  const double fd = -law.damping(p, nm.sn, g.mstar) * g.vn;
  const Vec3 ft = law.tangential(p, g, nm, law.damping, h);
  F = (nm.fn + fd + fextra) * g.n + ft;
  M = law.rolling ? law.rolling(p, g, nm, Rroll, spring) : Vec3{};
  return true;
}

// Law combinations with a devirtualised path: {hertz, jkr} + viscoelastic_e + mindlin, no
// rolling, no extras. Generic = anything else (function pointers).
enum class FastKind { Generic, HertzViscoMindlin, JkrViscoMindlin };

inline FastKind fast_kind(const Law& law) {
  using namespace kernels;
  if (law.rolling || !law.extras.empty() || law.damping != &viscoelastic_damping ||
      law.tangential != &mindlin_tangential)
    return FastKind::Generic;
  if (law.normal == &hertz_normal) return FastKind::HertzViscoMindlin;
  if (law.normal == &jkr_normal) return FastKind::JkrViscoMindlin;
  return FastKind::Generic;
}

// evaluate() for the combination K (not Generic), kernels inlined; the same operations in the
// same order, so the same bits.
template <FastKind K>
inline bool evaluate_fast(const PairParams& p, const Geom& g, History& h, Vec3& F, Vec3& M) {
  static_assert(K != FastKind::Generic);
  using namespace kernels;
  const Normal nm = K == FastKind::JkrViscoMindlin ? jkr_normal_inline(p, g, h) : hertz_normal_inline(p, g);
  const double fextra = 0;
  if (!nm.active) {
    const uint32_t bonds = h.bonded;
    h = History{};
    h.bonded = bonds;
    F = fextra * g.n;
    M = {};
    return false;
  }
  const double fd = -viscoelastic_damping_inline(p, nm.sn, g.mstar) * g.vn;
  const Vec3 ft = mindlin_tangential_inline(
      p, g, nm, [](const PairParams& pp, double st, double ms) { return viscoelastic_damping_inline(pp, st, ms); }, h);
  F = (nm.fn + fd + fextra) * g.n + ft;
  M = {};
  return true;
}

}  // namespace spreadlab::contact
