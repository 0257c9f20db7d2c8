// The effects table: ONE ENTRY PER EFFECT (see effects.h for the conventions).
#include "engine/gap/effects.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/util/errors.h"

namespace spreadlab::gap {

namespace {

using scene::Scene;

// An effect whose strength is the value of one numeric key.
Effect key_effect(const char* name, const char* key, const char* doc, double off, double lo, double hi,
                  bool log_scale = false) {
  Effect e;
  e.name = name;
  e.keys = {key};
  e.strength_doc = doc;
  e.off = off;
  e.lo = lo;
  e.hi = hi;
  e.log_scale = log_scale;
  const std::string k = key;
  e.apply = [k](Scene& s, double v) { s.set_value(k, v, "gap effect"); };
  e.baseline = [k](const Scene& s) { return s.num(k); };
  return e;
}

std::vector<Effect> make_table() {
  std::vector<Effect> t;
  // 8.1 rolling resistance (contact.rolling chooses epsd | cdt; active when mu_r > 0)
  t.push_back(key_effect("rolling_resistance", "material.rolling_friction",
                         "rolling friction coefficient mu_r (-)", 0.0, 0.0, 0.3));
  // 8.2 cohesion level: multiplier of the (Eq. 4 scaled) surface energy
  t.push_back(key_effect("cohesion", "material.cohesion_multiplier",
                         "surface-energy multiplier (-), pull-off force 3 pi gamma R* scales with it", 1.0, 0.5,
                         8.0, true));
  // 8.3 shape: volume-equivalent spheres (0) or the multi-sphere templates (1); discrete
  {
    Effect e;
    e.name = "sphericity";
    e.keys = {"powder.shape"};
    e.strength_doc = "shape irregularity: 0 = volume-equivalent spheres, 1 = the multi-sphere clumps (discrete)";
    e.off = 1.0;
    e.lo = 0.0;
    e.hi = 1.0;
    e.discrete = true;
    e.apply = [](Scene& s, double v) { s.set_value("powder.shape", std::string(v < 0.5 ? "spheres" : "clumps"), "gap effect"); };
    e.baseline = [](const Scene& s) { return s.str("powder.shape") == "spheres" ? 0.0 : 1.0; };
    t.push_back(e);
  }
  // 8.4 fines missed by imaging
  t.push_back(key_effect("fines", "powder.fines_fraction", "number fraction of fines below 15 um (-)", 0.0, 0.0, 0.3));
  // 8.5 stiffness: a multiple of the scene's E (gamma follows by Eq. 4 when scale_gamma)
  {
    Effect e;
    e.name = "stiffness";
    e.keys = {"material.E"};
    e.strength_doc = "multiplier of the scene's Young's modulus (-); gamma follows by Eq. 4 if material.scale_gamma";
    e.off = 1.0;
    e.lo = 0.3;
    e.hi = 10.0;
    e.log_scale = true;
    e.apply = [](Scene& s, double v) { s.set_value("material.E", s.num("material.E") * v, "gap effect"); };
    e.baseline = [](const Scene&) { return 1.0; };
    t.push_back(e);
  }
  // 8.6 air drag (engine/body/air_drag.cpp): the viscosity multiplier of still air
  t.push_back(key_effect("air_drag", "air.viscosity_multiplier",
                         "multiplier of still air's viscosity (-): 1 = air at 20 C, up to 2 for air the blade sets moving",
                         0.0, 0.0, 2.0));
  // 8.7 capillary bridges (Willett et al. 2000, engine/contact/capillary.cpp). Not a default
  // candidate: the bridge force at contact, 2 pi R* sigma (3.4e-6 N for water), is ~3000 x a
  // 30 um particle's weight whatever the volume, and blows up the fast tier's time step (the
  // volume only sets the rupture distance); it needs its own dt check before it can be scanned.
  {
    Effect e = key_effect("capillary", "contact.liquid_volume", "liquid volume per bridge (m^3)", 0.0, 0.0, 2e-16);
    e.default_candidate = false;
    t.push_back(e);
  }
  // 8.8 base friction
  {
    Effect e = key_effect("base_friction", "walls.base_friction", "particle-base friction coefficient (-)", 0.5, 0.1, 1.0);
    e.baseline = [](const Scene& s) {
      const double b = s.num("walls.base_friction");
      return b >= 0 ? b : s.num("material.friction");
    };
    t.push_back(e);
  }
  return t;
}

}  // namespace

std::vector<double> Effect::grid(const Scene& base, int n_extra) const {
  const double b = baseline ? baseline(base) : off;
  std::vector<double> g{b};
  auto u = [&](double v) { return log_scale ? std::log(v) : v; };
  auto from_u = [&](double x) { return log_scale ? std::exp(x) : x; };
  const double tol = 1e-3 * (log_scale ? 1.0 : (hi - lo));
  const bool at_lo = std::abs(u(b) - u(lo)) <= tol, at_hi = std::abs(u(hi) - u(b)) <= tol;
  if (discrete) {
    g = {lo, hi};
  } else if (at_lo != at_hi) {
    // the baseline at one end of the range (an effect that is off): all n_extra points on the
    // way to the other end, evenly, so that a strength halfway is simulated, not interpolated
    // linearly between off and the far end (found: rolling resistance at 0.2 was read from
    // 0 and 0.3 alone, and cohesion fitted its data better than its own response did)
    const double far = at_lo ? hi : lo;
    for (int k = 1; k <= n_extra; ++k) g.push_back(from_u(u(b) + (u(far) - u(b)) * k / n_extra));
  } else if (at_lo && at_hi) {  // a range of one point
    g.push_back(lo);
  } else {
    // the baseline inside the range: the near end (the fit may go either way), and n_extra
    // points evenly from the baseline to the end with more room (found: cohesion with only
    // 0.5, 1 and 8 read a hidden 3.3 off a straight line in log s from 1 to 8 and lost to
    // rolling resistance; stiffness with 0.3, 1, 10 likewise)
    const bool up = u(hi) - u(b) >= u(b) - u(lo);
    const double far = up ? hi : lo, near = up ? lo : hi;
    g.push_back(near);
    for (int k = 1; k <= n_extra; ++k) g.push_back(from_u(u(b) + (u(far) - u(b)) * k / n_extra));
  }
  std::sort(g.begin(), g.end());
  std::vector<double> out;
  for (double v : g)
    if (out.empty() || std::abs(u(v) - u(out.back())) > tol) out.push_back(v);
  return out;
}

const std::vector<Effect>& effects() {
  static const std::vector<Effect> t = make_table();
  return t;
}

const Effect* find_effect(const std::string& name) {
  for (const auto& e : effects())
    if (e.name == name) return &e;
  return nullptr;
}

std::vector<std::string> effect_names() {
  std::vector<std::string> n;
  for (const auto& e : effects()) n.push_back(e.name);
  return n;
}

const Effect& effect_named(const std::string& name, const std::string& where) {
  if (const Effect* e = find_effect(name)) return *e;
  std::string known;
  for (const auto& n : effect_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(where + ": unknown effect '" + name + "' (known: " + known + ")");
}

std::vector<const Effect*> parse_effect_list(const std::string& csv) {
  std::vector<const Effect*> out;
  if (csv.empty() || csv == "all") {
    for (const auto& e : effects())
      if (csv == "all" || e.default_candidate) out.push_back(&e);
    return out;
  }
  std::stringstream ss(csv);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const Effect* e = &effect_named(item, "--effects");
    if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
  }
  if (out.empty()) throw InputError("--effects: no effect named");
  return out;
}

Scene with_effect(const Scene& base, const Effect& e, double s) {
  Scene out = base;
  e.apply(out, s);
  return out;
}

double strength_towards_far_end(const Scene& base, const Effect& e, double f) {
  const double b = e.baseline ? e.baseline(base) : e.off;
  if (e.discrete) return b < 0.5 ? e.hi : e.lo;
  const bool up = e.log_scale ? std::log(e.hi / b) >= std::log(b / e.lo) : (e.hi - b) >= (b - e.lo);
  const double end = up ? e.hi : e.lo;
  return e.log_scale ? b * std::pow(end / b, f) : b + f * (end - b);
}

}  // namespace spreadlab::gap
