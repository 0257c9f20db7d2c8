#include "engine/core/model.h"

#include "engine/contact/jkr.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/util/errors.h"

namespace spreadlab {

contact::PairParams make_pair_params(const Material& a, const Material& b) {
  contact::PairParams p;
  p.Estar = 1.0 / ((1 - a.nu * a.nu) / a.E + (1 - b.nu * b.nu) / b.E);
  p.Gstar = 1.0 / (2 * (2 - a.nu) * (1 + a.nu) / a.E + 2 * (2 - b.nu) * (1 + b.nu) / b.E);
  const double e = 0.5 * (a.restitution + b.restitution);
  if (e >= 1.0) {
    p.beta = 0;
  } else {
    const double le = std::log(e);
    p.beta = le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi);
  }
  p.mu = 0.5 * (a.friction + b.friction);
  p.gamma = std::sqrt(a.gamma * b.gamma);
  p.mu_r = 0.5 * (a.rolling_friction + b.rolling_friction);
  if (p.gamma > 0) {
    p.jkr_c = contact::jkr::c_coeff(p.gamma, p.Estar);
    p.jkr_k = 4.0 * std::sqrt(std::numbers::pi * p.gamma * p.Estar);
    const double c1 = contact::jkr::critical_overlap(1.0, p.gamma, p.Estar);  // m, at R* = 1 m
    p.jkr_break3 = c1 * c1 * c1;
  }
  return p;
}

double rayleigh_time(double radius, const Material& m) {
  const double G = m.E / (2 * (1 + m.nu));
  return std::numbers::pi * radius * std::sqrt(m.rho / G) / (0.1631 * m.nu + 0.8766);
}

double rayleigh_time(const Model& model) {
  double t = 1e300;
  for (const auto& ty : model.types)
    t = std::min(t, rayleigh_time(ty.shape.min_radius(), model.materials.at(ty.material)));
  return t;
}

double Model::min_sphere_radius() const {
  double r = 1e300;
  for (const auto& t : types) r = std::min(r, t.shape.min_radius());
  return r;
}

double Model::max_sphere_radius() const {
  double r = 0;
  for (const auto& t : types) r = std::max(r, t.shape.max_radius());
  return r;
}

void Model::finalize() {
  if (materials.empty()) throw InputError("model: no materials");
  if (types.empty()) throw InputError("model: no clump types");
  if (!law.normal || !law.damping || !law.tangential) throw InputError("model: contact law not set");
  const size_t n = materials.size();
  for (const auto& m : materials)
    if (!(m.E > 0) || !(m.rho > 0) || !(m.nu >= 0 && m.nu < 0.5) || !(m.restitution > 0 && m.restitution <= 1))
      throw InputError("material '" + m.name + "': E, rho must be > 0, nu in [0, 0.5), restitution in (0, 1]");
  pair_params.assign(n * n, {});
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      auto p = make_pair_params(materials[i], materials[j]);
      p.liquid_volume = liquid_volume;
      p.eta_r = rolling_eta;
      pair_params[i * n + j] = p;
    }
  for (const auto& o : friction_overrides) {
    if (o.a < 0 || o.b < 0 || static_cast<size_t>(o.a) >= n || static_cast<size_t>(o.b) >= n)
      throw InputError("model: friction override for an unknown material");
    pair_params[static_cast<size_t>(o.a) * n + static_cast<size_t>(o.b)].mu = o.mu;
    pair_params[static_cast<size_t>(o.b) * n + static_cast<size_t>(o.a)].mu = o.mu;
  }
  for (auto& t : types) {
    if (t.material < 0 || static_cast<size_t>(t.material) >= n)
      throw InputError("clump type '" + t.shape.name + "': unknown material index");
    const double rho = materials[static_cast<size_t>(t.material)].rho;
    t.mass = rho * t.shape.volume;
    t.inertia = principal_inertia(t.shape, rho);
    t.inv_mass = 1.0 / t.mass;
    t.inv_inertia = {1.0 / t.inertia.x, 1.0 / t.inertia.y, 1.0 / t.inertia.z};
    t.isotropic = t.inertia.x == t.inertia.y && t.inertia.y == t.inertia.z;
    const auto plus_zero = [](double v) { return v == 0 && !std::signbit(v); };
    t.lone_at_origin = t.shape.centres.size() == 1 && plus_zero(t.shape.centres[0].x) &&
                       plus_zero(t.shape.centres[0].y) && plus_zero(t.shape.centres[0].z);
    t.d_v = t.shape.d_v();
  }
  compound_types = std::any_of(types.begin(), types.end(), [](const ClumpType& t) { return !t.plain_sphere(); });
  if (!body_forces.empty() && !(air.viscosity >= 0 && air.density >= 0 && std::isfinite(air.viscosity) &&
                                std::isfinite(air.density)))
    throw InputError("air: viscosity and density must be finite and >= 0");
  // the largest separation at which any law part still acts (JKR bond, liquid bridge)
  interaction_range = 0;
  const double rmax = max_sphere_radius();
  for (const auto& p : pair_params) {
    if (p.gamma > 0) {
      // |critical overlap| grows with R*: evaluate at the largest R* (= rmax for a wall)
      const double ac = std::cbrt(std::numbers::pi * p.gamma * rmax * rmax / (4 * p.Estar));
      const double dc = ac * ac / rmax - std::sqrt(4 * std::numbers::pi * p.gamma * ac / p.Estar);
      interaction_range = std::max(interaction_range, -dc);
    }
    for (const auto range : law.ranges) interaction_range = std::max(interaction_range, range(p, rmax));
  }
  if (stepping.skin <= 0) stepping.skin = 0.4 * min_sphere_radius();
  const double tr = rayleigh_time(*this);
  if (!(stepping.dt > 0) || stepping.dt > tr)
    throw InputError("time step dt = " + std::to_string(stepping.dt) +
                     " s is above the Rayleigh time " + std::to_string(tr) +
                     " s (smallest sphere); lower run.dt_factor below 1");
}

}  // namespace spreadlab
