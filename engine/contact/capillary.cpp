// Capillary (liquid) bridge between two spheres, the humidity effect (physics.md section 8.7),
// after the closed form of Willett, Adams, Johnson & Seville (2000) for equal spheres with
// R* for unequal ones: F = 2 pi R* sigma cos(theta) / (1 + 1.05 s^ + 2.5 s^2),
// s^ = s sqrt(R*/V), s >= 0 the separation, V the liquid volume per bridge. The bridge forms on
// touch and ruptures at s_rup = (1 + theta/2) V^(1/3) (Lian et al. 1993). Attractive, so the
// force on i along n is -F. Strength = liquid volume per contact (0 = off).
#include <cmath>
#include <numbers>

#include "engine/contact/law.h"

namespace spreadlab::contact::kernels {

namespace {
constexpr uint32_t kBridge = 2u;  // History::bonded bit of a liquid bridge
}

double capillary_range(const PairParams& p, double) {
  if (p.liquid_volume <= 0) return 0.0;
  return (1.0 + 0.5 * p.contact_angle) * std::cbrt(p.liquid_volume);
}

bool capillary_extra(const PairParams& p, const Geom& g, History& h, double& fn_out) {
  fn_out = 0;
  if (p.liquid_volume <= 0) return false;
  const double s = g.overlap > 0 ? 0.0 : -g.overlap;
  if (!(h.bonded & kBridge)) {
    if (g.overlap <= 0) return false;
    h.bonded |= kBridge;
  } else if (s > capillary_range(p, g.Rstar)) {
    h.bonded &= ~kBridge;
    return false;
  }
  const double sh = s * std::sqrt(g.Rstar / p.liquid_volume);
  fn_out = -2.0 * std::numbers::pi * g.Rstar * p.liquid_tension * std::cos(p.contact_angle) /
           (1.0 + 1.05 * sh + 2.5 * sh * sh);
  return true;
}

}  // namespace spreadlab::contact::kernels
