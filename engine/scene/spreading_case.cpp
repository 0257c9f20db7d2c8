#include "engine/scene/spreading_case.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "engine/body/body_force.h"
#include "engine/contact/registry.h"
#include "engine/scene/powder.h"
#include "engine/util/errors.h"

namespace spreadlab::scene {

double scaled_gamma(const Scene& s, double E) {
  double g = s.num("material.gamma_measured");
  if (s.flag("material.scale_gamma")) g *= std::pow(E / s.num("material.E_measured"), 0.4);
  return g * s.num("material.cohesion_multiplier");
}


Model soften(const Model& full, const Scene& s, double factor) {
  Model m = full;
  for (size_t i = 0; i < m.materials.size(); ++i) {
    m.materials[i].E *= factor;
    m.materials[i].gamma = scaled_gamma(s, m.materials[i].E);
  }
  m.stepping.dt = s.num("run.dt_factor") * rayleigh_time(m.min_sphere_radius(), m.materials[0]);
  // the skin stays the full model's (the same spheres)
  return m;
}

Model build_model(const Scene& s, const Powder& powder) {
  if (powder.clumps.empty()) throw InputError(s.source() + ": key 'powder.clumps': no clumps to pour");
  Model m;
  Material p;
  p.name = "particle";
  p.E = s.num("material.E");
  p.nu = s.num("material.nu");
  p.rho = s.num("material.density");
  p.restitution = s.num("material.restitution");
  p.friction = s.num("material.friction");
  p.gamma = scaled_gamma(s, p.E);
  p.rolling_friction = s.num("material.rolling_friction");
  Material base = p, blade = p;
  base.name = "base";
  blade.name = "blade";
  m.materials = {p, base, blade};
  const double bf = s.num("walls.base_friction"), blf = s.num("walls.blade_friction");
  if (bf >= 0) m.friction_overrides.push_back({0, 1, bf});
  if (blf >= 0) m.friction_overrides.push_back({0, 2, blf});

  contact::LawNames names;
  names.normal = s.str("contact.normal");
  names.damping = s.str("contact.damping");
  names.tangential = s.str("contact.tangential");
  names.rolling = p.rolling_friction > 0 ? s.str("contact.rolling") : "none";
  if (s.num("contact.liquid_volume") > 0) names.extras.push_back("capillary");
  m.law = contact::make_law(names);
  m.liquid_volume = s.num("contact.liquid_volume");
  if (s.num("air.viscosity_multiplier") > 0) {
    m.body_forces.push_back(body::make_body_force("air_drag"));
    m.air.viscosity = s.num("air.viscosity_multiplier") * s.num("air.viscosity");
    m.air.density = s.num("air.density");
  }

  std::vector<ClumpTemplate> units;
  for (size_t i = 0; i < powder.unit_shapes.size(); ++i)
    units.push_back(make_clump_template(powder.unit_shapes[i], "shape" + std::to_string(i)));
  m.types.reserve(powder.clumps.size());
  for (const auto& c : powder.clumps) {
    ClumpType t;
    t.shape = powder::scale_template(units.at(static_cast<size_t>(c.shape)), c.scale);
    t.shape.size_class = c.size_class;
    t.shape.d_a = c.d_a;
    t.material = 0;
    m.types.push_back(std::move(t));
  }

  const double D = s.num("powder.D");
  const double L = s.num("domain.length_over_D") * D, W = s.num("domain.width_over_D") * D;
  m.domain.periodic_y = true;
  m.domain.width = W;
  m.domain.x_min = 0;
  m.domain.x_max = L;
  const double cd = s.num("base.cylinder_diameter_over_D") * D;
  m.base.enabled = true;
  m.base.radius = 0.5 * cd;
  m.base.pitch = cd;
  m.base.x_first = 0.5 * cd;
  m.base.z_axis = -0.5 * cd;
  m.base.count = static_cast<int>(std::floor(L / cd));
  m.base.material = 1;
  m.blade.enabled = true;
  m.blade.thickness = s.num("blade.thickness_over_D") * D;
  m.blade.height = s.num("blade.height_over_D") * D;
  m.blade.material = 2;
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 1});  // end walls
  m.planes.push_back({{L, 0, 0}, {-1, 0, 0}, 1});
  m.stepping.gravity = {0, 0, -9.81};
  m.stepping.max_speed = s.num("run.max_speed_over_U") * s.num("blade.speed");
  m.stepping.balance_threads = s.flag("run.balance_threads");
  m.stepping.close_list = s.flag("run.close_list");
  m.stepping.skin_tune = s.flag("run.skin_tune");
  const std::string lanes = s.str("run.contact_lanes");
  m.stepping.contact_lane_width = lanes == "widest" ? 8 : lanes == "avx2" ? 4 : 0;
  double rmin = 1e300;
  for (const auto& t : m.types) rmin = std::min(rmin, t.shape.min_radius());
  m.stepping.dt = s.num("run.dt_factor") * rayleigh_time(rmin, p);
  m.stepping.skin = s.num("run.skin_over_rmin") * rmin;
  return m;
}

CaseParams case_params(const Scene& s, const Model& m) {
  CaseParams c;
  c.D = s.num("powder.D");
  c.U = s.num("blade.speed");
  c.t0 = c.D / c.U;
  c.gap = s.num("blade.gap_over_D") * c.D;
  c.length = s.num("domain.length_over_D") * c.D;
  c.width = s.num("domain.width_over_D") * c.D;
  c.cylinder_d = s.num("base.cylinder_diameter_over_D") * c.D;
  c.blade_thickness = s.num("blade.thickness_over_D") * c.D;
  c.blade_height = s.num("blade.height_over_D") * c.D;
  c.x_start = s.num("blade.start_over_D") * c.D;
  c.heap_length = s.num("bed.heap_length_over_D") * c.D;
  c.layer_length = s.num("run.layer_length_over_D") * c.D;
  c.analysis_length = std::min(s.num("run.analysis_length_over_D") * c.D, c.layer_length);
  c.x_window_to = c.x_start + c.layer_length;
  c.x_window_from = c.x_window_to - c.analysis_length;
  c.x_end = c.x_start + c.layer_length + c.blade_thickness;
  c.E = m.materials[0].E;
  c.gamma = m.materials[0].gamma;
  c.rayleigh = rayleigh_time(m);
  c.dt = m.stepping.dt;
  c.flow_window = s.num("output.flow_window_over_t0") * c.t0;
  c.snapshot_interval = s.num("output.snapshot_interval_over_t0") * c.t0;
  c.m0 = m.materials[0].rho * std::numbers::pi / 6.0 * c.D * c.D * c.D;
  if (c.x_start < c.blade_thickness)
    throw InputError(s.source() + ": key 'blade.start_over_D': the blade (thickness " +
                     std::to_string(s.num("blade.thickness_over_D")) + " D) must start inside the domain");
  if (c.x_start + c.heap_length > c.length)
    throw InputError(s.source() + ": key 'bed.heap_length_over_D': the heap does not fit in the domain");
  if (c.x_end + c.heap_length > c.length)
    throw InputError(s.source() + ": key 'run.layer_length_over_D': blade start + layer + blade thickness + heap (" +
                     std::to_string((c.x_end + c.heap_length) / c.D) + " D) exceeds domain.length_over_D");
  return c;
}

std::map<std::string, std::vector<std::string>> derived_comments(const CaseParams& p) {
  std::map<std::string, std::vector<std::string>> d;
  char buf[256];
  std::snprintf(buf, sizeof buf, "gamma used = %.6g J/m^2 (Eq. 4: gamma_measured (E/E_measured)^(2/5) x cohesion_multiplier)", p.gamma);
  d["material"].push_back(buf);
  std::snprintf(buf, sizeof buf, "Rayleigh time T_R = %.6g s (smallest sphere); dt = %.6g s", p.rayleigh, p.dt);
  d["run"].push_back(buf);
  std::snprintf(buf, sizeof buf, "t0 = D/U = %.6g s; flow window = %.6g s", p.t0, p.flow_window);
  d["run"].push_back(buf);
  std::snprintf(buf, sizeof buf, "analysed layer x in [%.6g, %.6g] m; blade front ends at x = %.6g m",
                p.x_window_from, p.x_window_to, p.x_end);
  d["run"].push_back(buf);
  return d;
}

}  // namespace spreadlab::scene

#include "engine/scene/powder.h"

namespace spreadlab::scene {

namespace {
std::string resolve(const Scene& s, const std::string& rel) {
  namespace fs = std::filesystem;
  if (fs::path(rel).is_absolute()) return rel;
  const fs::path scene_dir = fs::path(s.source()).parent_path();
  if (!scene_dir.empty() && fs::exists(scene_dir / rel)) return (scene_dir / rel).string();
  if (fs::exists(fs::path(SPREADLAB_SOURCE_DIR) / rel)) return (fs::path(SPREADLAB_SOURCE_DIR) / rel).string();
  return rel;
}
}  // namespace

Powder sample_case_powder(const Scene& s) {
  powder::Psd psd = powder::Psd::paper();
  const auto& um = s.array("powder.psd_um");
  const auto& F = s.array("powder.psd_cdf");
  if (um.size() != F.size())
    throw InputError(s.source() + ": keys 'powder.psd_um' and 'powder.psd_cdf' must have the same length");
  psd.d.clear();
  for (double d : um) psd.d.push_back(d / 1e6);  // d / 1e6 rounds to the same double as the literal
  psd.F = F;
  psd.fines_fraction = s.num("powder.fines_fraction");
  try {
    psd.validate();
  } catch (const InputError& e) {
    throw InputError(s.source() + ": keys 'powder.psd_um'/'powder.psd_cdf': " + e.what());
  }
  const powder::ShapeSet shapes = powder::load_shapes(resolve(s, s.str("powder.shapes_file")));
  const auto mode = s.str("powder.shape") == "spheres" ? powder::ShapeMode::Spheres : powder::ShapeMode::Clumps;
  const auto drawn = powder::sample_powder(static_cast<int>(s.integer("powder.clumps")), psd, shapes,
                                           static_cast<uint64_t>(s.integer("run.seed")), mode);
  Powder p;
  // unit shape 0: a sphere of diameter 1 (fines, and every clump in "spheres" mode)
  p.unit_shapes.push_back({SphereSpec{{0, 0, 0}, 0.5}});
  std::vector<std::vector<int>> id(shapes.classes.size());
  for (size_t c = 0; c < shapes.classes.size(); ++c)
    for (const auto& t : shapes.classes[c]) {
      id[c].push_back(static_cast<int>(p.unit_shapes.size()));
      p.unit_shapes.push_back(t.spheres);
    }
  for (const auto& d : drawn) {
    Powder::Clump c;
    c.d_a = d.d_a;
    c.size_class = d.cls < 0 ? static_cast<int>(shapes.classes.size()) : d.cls;
    if (d.spheres.size() == 1) {
      c.shape = 0;
      c.scale = 2 * d.spheres[0].radius;
    } else {
      c.shape = id.at(static_cast<size_t>(d.cls)).at(static_cast<size_t>(d.shape));
      c.scale = d.d_a;
    }
    p.clumps.push_back(c);
  }
  return p;
}

}  // namespace spreadlab::scene
