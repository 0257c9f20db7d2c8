// Clump templates: rigid unions of overlapping spheres (the multi-sphere method).
#pragma once
#include <string>
#include <vector>

#include "engine/core/vec3.h"

namespace spreadlab {

struct SphereSpec {
  Vec3 centre;    // m, in the template's input frame
  double radius;  // m
};

// A template after make_clump_template(): sphere centres in the principal frame with the
// origin at the centre of mass of the UNION (overlaps counted once).
struct ClumpTemplate {
  std::string name;
  int size_class = 0;           // powder size class (0..3), -1 if none
  std::vector<Vec3> centres;    // m, principal frame, relative to the centre of mass
  std::vector<double> radii;    // m
  double volume = 0;            // m^3, volume of the union
  Vec3 inertia_per_density;     // m^5, principal moments of inertia divided by density
  Quat principal_to_input;      // rotation from the principal frame to the input frame
  Vec3 com_in_input;            // m, centre of mass in the input frame
  double bounding_radius = 0;   // m, max |centre| + radius
  double d_a = 0;               // m, projected-area diameter at rest (0 = not computed)

  double d_v() const;           // m, volume-equivalent diameter (6 V / pi)^(1/3)
  double min_radius() const;
  double max_radius() const;
};

// Computes the union's volume, centre of mass and inertia tensor and moves the spheres into the
// principal frame. Integration: a 2-D midpoint grid of `resolution` x `resolution` columns over
// the bounding box in x-y; along z each column's union of sphere chords is found exactly and
// its moments integrated analytically. The error is that of 2-D midpoint quadrature of smooth
// column integrals with a square-root edge: about 1e-5 relative at the default resolution of
// 400 (tests/core/test_clump_template.cpp checks < 0.5 % on analytic lens-overlap cases, and
// a lone sphere to 1e-4).
ClumpTemplate make_clump_template(const std::vector<SphereSpec>& spheres,
                                  const std::string& name = "", int resolution = 400);

// Principal moments of a template in the order of its principal axes (x, y, z) for density rho.
inline Vec3 principal_inertia(const ClumpTemplate& t, double rho) {
  return rho * t.inertia_per_density;
}

}  // namespace spreadlab
