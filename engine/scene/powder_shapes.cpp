// Generation of the multi-sphere shape templates (physics.md section 1, "Shapes").
//
// Gas-atomised 316L: near-spheres with satellites, some doublets and elongated particles, the
// smaller ones rounder. For each class a fixed plan of archetypes (below) is filled by rejection
// sampling from one std::mt19937_64 stream: an archetype's parameters are drawn, the clump is put
// at rest (lowest centre of mass), scaled to d_a = 1, and accepted only if
//   - every sphere radius >= 5 um / (the class's smallest d_a) (the time-step rule), and
//   - its aspect ratio and d_v / d_a lie in the class's window.
// The windows make the aspect ratio grow with class (about 1.05 -> 1.3) and set d_v / d_a so
// that the population's volume-equivalent mean diameter (sum d_v^3 / N)^(1/3) is 33.4 um with
// the paper's size distribution (d_v / d_a about 0.945 weighted by d_a^3; the large classes
// dominate that weight, so they are the least compact).
// Sphere coordinates are rounded to 1e-10 (units of d_a) so that the stored file reproduces the
// generated values exactly.
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/scene/powder.h"
#include "engine/scene/powder_internal.h"

namespace spreadlab::powder {

namespace {

struct Archetype {
  const char* kind;
  int extra;  // satellites (or spheres of a cluster)
};

struct ClassSpec {
  std::vector<Archetype> plan;  // one entry per template
  double ar_lo, ar_hi;          // aspect-ratio window
  double q_lo, q_hi;            // d_v / d_a window
};

// The paper's four classes: 6, 8, 5, 5 templates.
const std::array<ClassSpec, 4>& class_specs() {
  static const std::array<ClassSpec, 4> specs = {{
      {{{"sphere", 0}, {"satellites", 1}, {"doublet", 0}, {"satellites", 1}, {"doublet", 0},
        {"satellites", 2}},
       1.00, 1.08, 0.955, 1.0 + 1e-9},
      {{{"satellites", 1}, {"satellites", 2}, {"doublet", 0}, {"satellites", 3}, {"elongated", 0},
        {"cluster", 3}, {"doublet", 1}, {"irregular", 1}},
       1.06, 1.16, 0.935, 0.990},
      {{{"satellites", 3}, {"doublet", 1}, {"elongated", 1}, {"cluster", 3}, {"irregular", 2}},
       1.14, 1.26, 0.920, 0.955},
      {{{"doublet", 2}, {"elongated", 2}, {"cluster", 4}, {"irregular", 2}, {"satellites", 4}},
       1.22, 1.38, 0.905, 0.940},
  }};
  return specs;
}

struct Rng {
  std::mt19937_64 g;
  double u() { return uniform01(g); }
  double u(double a, double b) { return a + (b - a) * uniform01(g); }
  Vec3 dir() {
    const double z = u(-1, 1), phi = u(0, 2 * std::numbers::pi), r = std::sqrt(std::max(0.0, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

// Adds a satellite of radius in [rlo, rhi] to a random sphere of s, partly sunk into it.
// Sunk deeper where the class's smallest radius is large (a satellite is then really a bump).
void add_satellite(std::vector<SphereSpec>& s, Rng& R, double rlo, double rhi) {
  const size_t host = std::min(s.size() - 1, static_cast<size_t>(R.u() * s.size()));
  const double r = R.u(rlo, std::max(rlo, rhi));
  const SphereSpec h = s[host];
  const Vec3 d = R.dir();
  s.push_back({h.centre + (h.radius + r * (rlo > 0.25 ? R.u(-0.9, 0.1) : R.u(-0.6, 0.4))) * d, r});
}

// Raw clump of an archetype: main radius about 0.5, before the scaling to d_a = 1. rm is the
// smallest radius the class allows in units of d_a; e in (0, 1] scales the elongation (class).
std::vector<SphereSpec> build(const Archetype& a, Rng& R, double rm, double e) {
  std::vector<SphereSpec> s;
  const std::string k = a.kind;
  const double sat_lo = rm * 1.02;
  if (k == "sphere") {
    s.push_back({{}, 0.5});
  } else if (k == "satellites") {
    s.push_back({{}, 0.5});
    for (int j = 0; j < a.extra; ++j) add_satellite(s, R, sat_lo, 0.42);
  } else if (k == "doublet") {
    const double r2 = R.u(std::max(sat_lo, 0.3), 0.5), dist = (0.5 + r2) * R.u(0.15, 0.3 + 0.4 * e);
    s.push_back({{-0.5 * dist, 0, 0}, 0.5});
    s.push_back({{0.5 * dist, 0, 0}, r2});
    for (int j = 0; j < a.extra; ++j) add_satellite(s, R, sat_lo, 0.3);
  } else if (k == "elongated") {
    double x = 0;
    for (int j = 0; j < 3; ++j) {
      if (j > 0) x += R.u(0.1, 0.15 + 0.2 * e);
      s.push_back({{x, R.u(-0.05, 0.05), R.u(-0.05, 0.05)}, R.u(std::max(sat_lo, 0.35), 0.5)});
    }
    for (int j = 0; j < a.extra; ++j) add_satellite(s, R, sat_lo, 0.3);
  } else if (k == "cluster") {
    const double ring = R.u(0.03, 0.05 + 0.3 * e);
    for (int j = 0; j < a.extra; ++j) {
      const double ang = 2 * std::numbers::pi * j / a.extra + R.u(-0.3, 0.3);
      s.push_back({{ring * std::cos(ang), ring * std::sin(ang), R.u(-0.05, 0.05)},
                   R.u(std::max(sat_lo, 0.3), 0.45)});
    }
  } else if (k == "irregular") {
    s.push_back({{}, 0.5});
    const double r = R.u(std::max(sat_lo, 0.25), 0.4);
    s.push_back({(0.5 + r * R.u(-0.5, 0.0)) * R.dir(), r});
    for (int j = 0; j < a.extra; ++j) add_satellite(s, R, sat_lo, 0.25);
  } else {
    throw std::logic_error(std::string("powder shapes: unknown archetype ") + a.kind);
  }
  return s;
}

double quantise(double v) { return std::round(v * 1e10) / 1e10; }

// The clump at rest scaled to d_a = 1 (coordinates rounded), with its derived values; false if it
// breaks the class's rules.
bool make_unit(const std::vector<SphereSpec>& raw, int resolution, double rm, const ClassSpec& cs,
               ShapeTemplate& t) {
  std::vector<SphereSpec> rest = at_rest_res(raw, resolution);
  const double da = std::sqrt(4.0 * projected_area(rest) / std::numbers::pi);
  for (auto& sp : rest) {
    sp.centre = {quantise(sp.centre.x / da), quantise(sp.centre.y / da), quantise(sp.centre.z / da)};
    sp.radius = quantise(sp.radius / da);
    if (sp.radius < rm) return false;
  }
  t.spheres = rest;
  if (resolution >= 400) {
    derive(t);
  } else {  // screening: a coarser union integral
    const ClumpTemplate T = make_clump_template(rest, "", resolution);
    t.dv_over_da = T.d_v();
    t.aspect_ratio = aspect_ratio_of(T);
  }
  return t.aspect_ratio >= cs.ar_lo && t.aspect_ratio <= cs.ar_hi && t.dv_over_da >= cs.q_lo &&
         t.dv_over_da <= cs.q_hi;
}

}  // namespace

ShapeSet generate_shapes(uint64_t seed) {
  ShapeSet set;
  set.seed = seed;
  set.generated_by = "spreadlab shapes generate --seed " + std::to_string(seed) + " --out assets/shapes";
  set.class_edges = Psd::paper().class_edges;
  set.min_sphere_radius = 5e-6;
  Rng R{std::mt19937_64(seed)};
  const auto& specs = class_specs();
  for (int c = 0; c < static_cast<int>(specs.size()); ++c) {
    const ClassSpec& cs = specs[c];
    const double rm = set.min_sphere_radius / set.class_edges[c];
    std::vector<ShapeTemplate> cls;
    for (int i = 0; i < static_cast<int>(cs.plan.size()); ++i) {
      ShapeTemplate t;
      t.cls = c;
      t.index = i;
      t.kind = cs.plan[i].kind;
      bool ok = false;
      for (int attempt = 0; attempt < 20000 && !ok; ++attempt) {
        const std::vector<SphereSpec> raw = build(cs.plan[i], R, rm, 0.25 * (c + 1));
        ok = make_unit(raw, 150, rm, cs, t) && make_unit(raw, 400, rm, cs, t);
      }
      if (!ok)
        throw std::logic_error("powder shapes: no " + t.kind + " template found for class " +
                               std::to_string(c));
      cls.push_back(std::move(t));
    }
    set.classes.push_back(std::move(cls));
  }
  return set;
}

}  // namespace spreadlab::powder
