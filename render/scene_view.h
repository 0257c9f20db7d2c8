// SceneView: what the renderer draws, as plain lists, with no GL and no engine types.
// It is built from a read-only view of the engine state (live run, replay, test scene) by
// render/scene_from_state.*; the GL renderer turns it into instance and line buffers.
// Units: metres in the engine's world frame (x spreading direction, y across, z up; z = 0 at
// the tops of the base cylinders).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace spreadlab::render {

using Vec3f = std::array<float, 3>;
using Rgb = std::array<float, 3>;  // linear 0..1

struct SphereInstance {
  Vec3f centre;   // m
  float radius;   // m
  float value;    // scalar to colour by (class, speed, u_x/U, id...), mapped by the colour map
  uint32_t clump; // owning clump id
};

struct ForceChain {   // one line per touching clump pair (centre to centre)
  Vec3f a, b;         // m
  float force;        // N, normal force magnitude
};

struct Box {          // axis-aligned box: the blade, the domain outline
  Vec3f lo, hi;       // m
  Rgb colour;
  bool wireframe = false;
};

struct CylinderRow {  // the rough base: cylinders along y, centres at x0 + k*pitch, z = z_axis
  float x0, x1;       // m, first and last cylinder centre
  float pitch, radius, z_axis, y0, y1;
  Rgb colour;
};

enum class ColourMode { SizeClass, Speed, UxOverU, ClumpId, InJam };

struct SceneView {
  std::vector<SphereInstance> spheres;
  std::vector<ForceChain> chains;
  std::vector<Box> boxes;
  std::vector<CylinderRow> bases;
  ColourMode colour_mode = ColourMode::SizeClass;
  float value_min = 0.f, value_max = 1.f;  // colour-map range of SphereInstance::value
  // Overlay text lines (time, t/t0, gap, speed, jam marker), drawn top-left.
  std::vector<std::string> overlay;
  bool jam_marker = false;
  // Domain bounds, for camera presets: m
  Vec3f domain_lo{0, 0, 0}, domain_hi{0, 0, 0};
  float blade_front_x = 0.f, blade_edge_z = 0.f;  // m, for the gap close-up camera
  // Legend: title (default: the colour mode's name, e.g. "speed") and, for SizeClass, one
  // label per class ("class 0", "class 1"... when empty).
  std::string legend_title;
  std::vector<std::string> class_labels;
};

}  // namespace spreadlab::render
