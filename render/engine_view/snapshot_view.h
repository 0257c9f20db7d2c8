// SceneView from the engine's state: a record::Snapshot (live session or replayed run
// directory) turned into the plain lists the renderer draws (render/scene_view.h).
//   spheres   every sphere of every clump; value per colour mode: size class, speed |v| (m/s),
//             u_x/U, clump id, "in a jam" (1 for the flagged clumps)
//   chains    one line per touching clump pair, clump centre to clump centre, force = the summed
//             normal force of its touching sphere pairs; periodic in y: the minimum image, and
//             lines whose minimum image crosses the domain's y boundary are skipped
//   boxes     the blade (solid) and the domain outline (wireframe)
//   bases     the row of base cylinders (z = 0 at their tops)
//   overlay   t, t/t0, gap/D, speed, and "JAM dt/t0 = ..." while a jam is on
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/record/session.h"
#include "engine/record/snapshot.h"
#include "render/scene_view.h"

namespace spreadlab::render {

// Colours the engine views use (tests look for them).
inline constexpr Rgb kBladeColour{0.20f, 0.42f, 0.90f};
inline constexpr Rgb kDomainColour{0.55f, 0.58f, 0.62f};
inline constexpr Rgb kBaseColour{0.50f, 0.50f, 0.52f};

struct ViewOptions {
  ColourMode colour = ColourMode::SizeClass;
  bool chains = true;
  float chain_min_force = 0.f;   // N: pairs with a summed force below this are left out
  bool overlay = true;
  // Jam state, from the caller's detector: the marker in the overlay and, for ColourMode::InJam,
  // which clumps are "in the jam".
  bool jam_active = false;
  double jam_duration_s = 0.0;              // how long the current jam has lasted
  std::vector<uint8_t> clump_in_jam;        // per clump; empty: gap_region_clumps() while jam_active
  std::vector<std::string> extra_overlay;   // appended after the standard lines
  // Speed colour range [0, speed_max_over_U * U]; u_x/U range [-ux_range, ux_range].
  float speed_max_over_U = 2.f, ux_range = 1.f;
};

// Clumps near the blade's gap (centre within reach_over_D * D of the front face in x, from the
// back face, and below the edge + reach): where the arch of a jam sits. One flag per clump.
std::vector<uint8_t> gap_region_clumps(const record::Snapshot& s, double reach_over_D = 3.0);

SceneView scene_view_from_snapshot(const record::Snapshot& s, const ViewOptions& opt = {});
SceneView scene_view_from_session(const record::SpreadingSession& session, const ViewOptions& opt = {});

// The overlay lines alone (t, t/t0, gap, speed, jam marker).
std::vector<std::string> overlay_lines(const record::Snapshot& s, const ViewOptions& opt);

}  // namespace spreadlab::render
