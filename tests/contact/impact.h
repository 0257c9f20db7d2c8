// Helpers of the contact tests: one- and two-sphere models and head-on impacts through the full
// World pipeline (neighbour list, force stage, integrator), with the measured rebound ratio,
// contact duration and peak force.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/contact/registry.h"
#include "engine/core/model.h"
#include "engine/core/world.h"

namespace spreadlab::testing {

inline double sphere_mass(double r, double rho) {
  return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// A model with one material and one sphere type of radius r, no gravity, no walls.
inline Model sphere_model(double r, const Material& mat, const contact::LawNames& law = {},
                          double dt = 2e-9) {
  Model m;
  m.materials.push_back(mat);
  m.law = contact::make_law(law);
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, r}});
  m.types.push_back(t);
  m.stepping.dt = dt;
  m.stepping.gravity = {0, 0, 0};
  return m;
}

struct ImpactResult {
  double ratio = 0;     // -, rebound speed / impact speed (normal, relative)
  double duration = 0;  // s, time with a non-zero contact force
  double peak = 0;      // N, largest |contact force|
  bool separated = false;  // the spheres left contact (and the force ended) within max_steps
  double v_after = 0;   // m/s, normal relative velocity after the impact (> 0 separating)
};

// Sphere of radius r hits the plane z = 0 at speed v (starting `gap` above it).
inline ImpactResult impact_plane(Model m, double r, double v, double gap = 1e-8,
                                 long max_steps = 2000000) {
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  World w(std::move(m));
  w.add_clump(0, {0, 0, r + gap}, {}, {0, 0, -v});
  ImpactResult res;
  bool touched = false;
  const double dt = w.model().stepping.dt;
  for (long k = 0; k < max_steps; ++k) {
    w.step();
    const double f = norm(w.state().sphere_force[0]);
    if (f > 0) {
      touched = true;
      res.duration += dt;
      res.peak = std::max(res.peak, f);
    } else if (touched) {
      res.separated = true;
      break;
    }
  }
  res.v_after = w.state().vel[0].z;
  res.ratio = res.v_after / v;
  return res;
}

// Two equal spheres of radius r approach head-on along x at relative speed v.
inline ImpactResult impact_pair(Model m, double r, double v, double gap = 1e-8,
                                long max_steps = 2000000) {
  World w(std::move(m));
  w.add_clump(0, {-(r + 0.5 * gap), 0, 0}, {}, {0.5 * v, 0, 0});
  w.add_clump(0, {r + 0.5 * gap, 0, 0}, {}, {-0.5 * v, 0, 0});
  ImpactResult res;
  bool touched = false;
  const double dt = w.model().stepping.dt;
  for (long k = 0; k < max_steps; ++k) {
    w.step();
    const double f = norm(w.state().sphere_force[0]);
    if (f > 0) {
      touched = true;
      res.duration += dt;
      res.peak = std::max(res.peak, f);
    } else if (touched) {
      res.separated = true;
      break;
    }
  }
  res.v_after = w.state().vel[1].x - w.state().vel[0].x;
  res.ratio = res.v_after / v;
  return res;
}

}  // namespace spreadlab::testing
