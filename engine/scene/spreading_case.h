// The paper's spreading experiment built from a scene (physics.md sections 1, 5, 6): the
// derived case parameters, the Model (materials, clump types, domain, rough base, blade, end
// walls, contact law) and the clumps to pour.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "engine/core/model.h"
#include "engine/scene/scene.h"

namespace spreadlab::scene {

// Everything derived from the scene, in SI units.
struct CaseParams {
  double D = 0;            // m, length scale (D90)
  double U = 0;            // m/s, blade speed
  double t0 = 0;           // s, D / U
  double gap = 0;          // m, blade edge above the base tops
  double length = 0, width = 0;    // m, domain
  double cylinder_d = 0;   // m
  double blade_thickness = 0, blade_height = 0;  // m
  double x_start = 0;      // m, blade front face at the start
  double heap_length = 0;  // m
  double layer_length = 0, analysis_length = 0;  // m
  double x_window_from = 0, x_window_to = 0;     // m, analysed part of the layer
  double x_end = 0;        // m, blade front face at the end (back face past the layer end)
  double E = 0, gamma = 0; // Pa, J/m^2 used in the simulation (gamma by Eq. 4 if scaled)
  double rayleigh = 0, dt = 0;  // s
  double flow_window = 0;  // s
  double snapshot_interval = 0;  // s
  double m0 = 0;           // kg, mass of a sphere of diameter D (A7 normalisation)
};

// The powder to pour: a few unit shapes (sphere lists in units of the particle size) and, per
// clump, which shape at which scale. Mass properties are integrated once per unit shape and
// scaled (volume ~ s^3, inertia ~ s^5), so 16,000 clumps cost 24 integrations.
struct Powder {
  std::vector<std::vector<SphereSpec>> unit_shapes;
  struct Clump {
    int shape = 0;       // index into unit_shapes
    double scale = 0;    // m per unit
    int size_class = 0;  // 0..3 (15-25, 25-35, 35-45, 45-55 um), 4 = fines
    double d_a = 0;      // m, projected-area diameter at rest
  };
  std::vector<Clump> clumps;
};

// The surface energy of paper Eq. 4: gamma_exp (E / E_exp)^(2/5) (if material.scale_gamma),
// times material.cohesion_multiplier.
double scaled_gamma(const Scene& s, double E);

// Draws the powder of the scene (size distribution, shapes, fines, shape mode), deterministic
// for run.seed. Relative shapes_file paths are tried against the scene file's folder, then the
// source tree.
Powder sample_case_powder(const Scene& s);

// Builds the Model: one clump type per clump, in the order of powder.clumps; the time step is
// run.dt_factor x the Rayleigh time of the smallest sphere.
Model build_model(const Scene& s, const Powder& powder);
// The same model with the particle stiffness scaled by `factor` (gamma by Eq. 4, dt by the
// new Rayleigh time), for the soft pre-settle of the bed.
Model soften(const Model& m, const Scene& s, double factor);

CaseParams case_params(const Scene& s, const Model& full_model);

// "section" -> comment lines for scene.toml: the scaled gamma, the Rayleigh time, dt, t0...
std::map<std::string, std::vector<std::string>> derived_comments(const CaseParams& p);

}  // namespace spreadlab::scene
