// The poured bed (physics.md section 5): clumps inserted without overlap on a lattice above the
// heap region in front of the lowered blade, with random orientations, then settled under
// gravity. To be fast, settling runs first with a softer particle stiffness (E and gamma by
// Eq. 4 scaled by bed.settle_soft_factor, so a larger time step) until the kinetic energy is
// below the threshold, then relaxes at full stiffness for bed.settle_relax_time. The settled
// bed is cached (keyed by every powder, material, contact, domain, base, bed and seed key) so
// that sweeps and the window start from it at once.
#include <functional>
#include <string>

#include "engine/core/world.h"
#include "engine/scene/scene.h"
#include "engine/scene/spreading_case.h"

#pragma once

namespace spreadlab::scene {

struct BedInfo {
  bool from_cache = false;
  std::string cache_path;     // "" when caching is off
  double settle_time = 0;     // s simulated (soft + relax)
  int64_t steps = 0;
  double ke_per_clump = 0;    // J, at the end
  double wall_seconds = 0;
};

using ProgressFn = std::function<void(const std::string& phase, double fraction)>;

// The key of the bed cache for this scene.
std::string bed_cache_key(const Scene& s);
std::string bed_cache_dir(const Scene& s);

// Lattice positions and orientations of the clumps (no overlaps), deterministic for run.seed.
void insert_clumps(const Scene& s, const CaseParams& c, World& world);

// Fills `world` (built with build_model, no clumps yet) with the settled bed, from the cache
// when it holds one. The blade is down (edge at z = 0) at its start position.
BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const ProgressFn& progress = {});

// Mean kinetic energy (translation + rotation) per clump, J.
double kinetic_energy_per_clump(const Model& m, const State& st);

}  // namespace spreadlab::scene
