// The powder of the spreading case (physics.md section 1): the number size distribution of the
// projected-area diameter d_a, its size classes, the multi-sphere shape templates of each class
// (generated, stored as data in assets/shapes/shapes.json) and the sampling of a population.
//
// Conventions
// - Lengths are metres, except inside a unit template, whose lengths are in units of its own
//   projected-area diameter at rest (d_a = 1).
// - "At rest" = the pose of LOWEST CENTRE OF MASS on a flat horizontal plane: the global minimum
//   over directions d of the support height h(d) = max_i (c_i . d + r_i) (centre of mass of the
//   union at the origin). The global minimum of potential energy is always a stable resting pose.
//   It is found exactly (to rounding): at the minimum one, two or three spheres touch the plane,
//   and all those configurations are enumerated (powder_geometry.cpp).
// - Projected area = area of the union of the spheres' discs seen from above (+z), by scanline
//   rasterisation: 2000 rows, each row's union of chords exact, midpoint rule across rows;
//   relative error < 1e-4 (tests: a disc, two overlapping discs against the analytic lens).
// - Aspect ratio = the longest over the shortest extent of the union along its principal axes of
//   inertia (extent along axis e = max_i (c_i . e + r_i) - min_i (c_i . e - r_i)).
// - Every random draw uses std::mt19937_64 and uniform01() below, never <random>'s
//   distributions, so that a seed gives the same result on every platform.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "engine/core/clump_template.h"

namespace spreadlab::powder {

// Uniform double in [0, 1) from the top 53 bits of one draw (platform independent).
inline double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// A number size distribution of d_a: piecewise-linear CDF through the knots (d[k], F[k]).
struct Psd {
  std::vector<double> d;            // m, strictly increasing
  std::vector<double> F;            // non-decreasing, F.front() = 0, F.back() = 1
  std::vector<double> class_edges;  // m, strictly increasing: class c is [edges[c], edges[c+1])
  // Fines (the sim-to-real "fines" effect, off in the paper): this number fraction of a sampled
  // population is single spheres with d uniform in [fines_min, d.front()].
  double fines_fraction = 0;
  double fines_min = 10e-6;         // m; 10 um keeps every sphere at >= 5 um radius

  // The paper's powder (physics.md section 1): knots (15,0), (20,0.10), (32,0.50), (45,0.90),
  // (55,1.00) um; classes 15-25, 25-35, 35-45, 45-55 um; no fines.
  static Psd paper();

  void validate() const;                      // throws InputError naming what is wrong
  double sample(double u) const;              // inverse CDF, u in [0, 1] -> d_a (m)
  double cdf(double d_a) const;               // F(d_a), 0 below and 1 above the knots
  int n_classes() const { return static_cast<int>(class_edges.size()) - 1; }
  // Class of d_a: 0..n_classes()-1; the top edge belongs to the last class; -1 outside the edges.
  int size_class(double d_a) const;
  std::vector<double> class_fractions() const;  // expected number fraction of each class
};

// One template: the unit clump at rest (z up, centre of mass at the origin, the long horizontal
// axis along x), lengths in units of d_a.
struct ShapeTemplate {
  int cls = 0, index = 0;
  std::string kind;                  // "sphere", "satellites", "doublet", "elongated", ...
  std::vector<SphereSpec> spheres;   // unit template
  double dv_over_da = 1;             // volume-equivalent diameter of the union / d_a
  double aspect_ratio = 1;
  double min_radius = 0;             // smallest sphere radius, units of d_a
};

struct ShapeSet {
  uint64_t seed = 0;
  std::string generated_by;             // the command that regenerates the file
  std::vector<double> class_edges;      // m, the classes the shapes were made for
  double min_sphere_radius = 5e-6;      // m, at the smallest size of each class
  std::vector<std::vector<ShapeTemplate>> classes;  // [class][index]
};

// 6, 8, 5, 5 templates for the paper's four classes, from `seed` (see powder_shapes.cpp).
ShapeSet generate_shapes(uint64_t seed);
// Reads shapes.json; recomputes the derived values and checks them and d_a = 1 at rest.
// Errors: InputError "PATH: what is wrong".
ShapeSet load_shapes(const std::string& path);
std::string shapes_json(const ShapeSet& s);  // the file's text (what load_shapes reads)

// The template (class, index) scaled to projected-area diameter d_a_m (m). InputError if absent.
std::vector<SphereSpec> scaled_spheres(const ShapeSet& s, int cls, int index, double d_a_m);
// One sphere at the origin with the volume of scaled_spheres(s, cls, index, d_a_m).
std::vector<SphereSpec> volume_equivalent_sphere(const ShapeSet& s, int cls, int index, double d_a_m);
// A unit template (made once by make_clump_template) scaled by `factor`: lengths x factor,
// volume x factor^3, inertia x factor^5. Avoids integrating the union once per clump.
ClumpTemplate scale_template(const ClumpTemplate& unit, double factor);

enum class ShapeMode { Clumps, Spheres };  // Spheres: the volume-equivalent sphere of each clump

struct PowderClump {
  int cls = 0;       // size class; -1 for a fine
  int shape = 0;     // template index in the class; -1 for a fine
  double d_a = 0;    // m, the sampled projected-area diameter
  std::vector<SphereSpec> spheres;  // m, centred on the centre of mass, in the rest frame
};

// n clumps: d_a from psd (or a fine, with probability psd.fines_fraction), the class from d_a,
// the template uniformly among the class's. Deterministic for a seed.
std::vector<PowderClump> sample_powder(int n, const Psd& psd, const ShapeSet& shapes, uint64_t seed,
                                       ShapeMode mode = ShapeMode::Clumps);

// Geometry (any sphere set, any units).
double projected_area(const std::vector<SphereSpec>& s);        // seen from +z, as given
std::vector<SphereSpec> at_rest(const std::vector<SphereSpec>& s);  // rest frame (see above)
double projected_area_diameter(const std::vector<SphereSpec>& s);   // sqrt(4 A / pi) at rest
double aspect_ratio(const std::vector<SphereSpec>& s);

}  // namespace spreadlab::powder
