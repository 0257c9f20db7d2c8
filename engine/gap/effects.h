// The candidate effects of the sim-to-real diagnosis (physics.md section 8, gap-diagnosis.md):
// each is an engine feature switched and scaled by scene keys, with ONE strength parameter, its
// off value (the paper baseline) and a plausible range. The table is effects.cpp: adding an
// effect = one entry there (name, keys, strength, off, range, how the strength sets the keys).
//
// Strength conventions (what `strength` means per effect; see effects.cpp):
//   rolling_resistance  material.rolling_friction = s            off 0    [0, 0.3]
//   cohesion            material.cohesion_multiplier = s         off 1    [0.5, 8]    (log)
//   sphericity          powder.shape: s < 0.5 -> spheres, else clumps; off 1 (the model's
//                       clumps); DISCRETE: only 0 and 1 exist (the engine has no partly
//                       irregular shapes), so its "fit" is a choice between two points
//   fines               powder.fines_fraction = s                off 0    [0, 0.3]
//   stiffness           material.E = s x (the scene's E); gamma follows by Eq. 4 when
//                       material.scale_gamma       off 1    [0.3, 10]   (log)
//   air_drag            air.viscosity_multiplier = s (x 1.8e-5 Pa s; engine/body/air_drag.cpp)
//                       off 0    [0, 2]
//   capillary           contact.liquid_volume = s (m^3 per bridge) off 0  [0, 2e-16]
//   base_friction       walls.base_friction = s  off = the scene's value (-1 = material.friction,
//                       so 0.5 in the paper)      [0.1, 1.0]
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "engine/scene/scene.h"

namespace spreadlab::gap {

struct Effect {
  std::string name;                 // e.g. "rolling_resistance"
  std::vector<std::string> keys;    // scene keys the strength sets
  std::string strength_doc;         // what the strength is, with its unit
  double off = 0;                   // the strength at which the effect is absent (paper baseline)
  double lo = 0, hi = 1;            // plausible range of the strength
  bool log_scale = false;           // responses are interpolated in log(strength)
  bool discrete = false;            // only the grid points exist (e.g. spheres vs clumps)
  // Tried when no --effects list is given. Off for an effect whose range the default tier
  // cannot simulate (capillary: see effects.cpp); it stays available by name.
  bool default_candidate = true;
  // Sets the keys of `scene` for strength s. The scene passed is the baseline as given, so an
  // effect may read it (stiffness: a multiple of the scene's E).
  std::function<void(scene::Scene&, double s)> apply;
  // The strength the baseline scene has for this effect (usually `off`; base friction: the
  // scene's own value).
  std::function<double(const scene::Scene&)> baseline;
  // Strengths simulated to build the response (log-spaced for log_scale effects; for discrete
  // effects the two points): the baseline's, n_extra points evenly from it to the end of the
  // range with more room (the last at that end), and the other end when the baseline is
  // inside the range.
  std::vector<double> grid(const scene::Scene& base, int n_extra) const;
};

// All effects, in the order they are reported.
const std::vector<Effect>& effects();
const Effect* find_effect(const std::string& name);
// The effect of that name; InputError "WHERE: unknown effect 'NAME' (known: ...)" when none.
const Effect& effect_named(const std::string& name, const std::string& where);
std::vector<std::string> effect_names();
// Parses "a,b,c"; "" = the default candidates, "all" = every effect; InputError listing the
// known names for an unknown one.
std::vector<const Effect*> parse_effect_list(const std::string& csv);
// The scene with effect e at strength s (the other effects as in base).
scene::Scene with_effect(const scene::Scene& base, const Effect& e, double s);
// The strength a fraction f of the way from the baseline's strength to the far end of e's range
// (the end with more room; in log for log effects); for a discrete effect its other value. The
// self-test draws its hidden strengths so, and the power study tries the draw's ends.
double strength_towards_far_end(const scene::Scene& base, const Effect& e, double f);

}  // namespace spreadlab::gap
