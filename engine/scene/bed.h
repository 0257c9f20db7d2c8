// The poured bed (physics.md section 5): clumps inserted without overlap on a lattice above the
// heap region in front of the lowered blade, with random orientations, then settled under
// gravity. To be fast, settling runs first with a softer particle stiffness (E and gamma by
// Eq. 4 scaled by bed.settle_soft_factor, so a larger time step) until the kinetic energy is
// below the threshold, then relaxes at full stiffness for bed.settle_relax_time. The settled
// bed is cached (keyed by every powder, material, contact, domain, base, bed and seed key) so
// that sweeps and the window start from it at once.
// A long pour checkpoints itself: every BedOptions::checkpoint_seconds of wall time, and when
// BedOptions::stop says so, the settling world is saved to CACHE_DIR/bed-KEY.partial (with its
// phase and clocks); the next make_bed with the same scene continues from it and reaches the
// bit-identical bed, then deletes it.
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
  bool resumed = false;       // continued a saved partial pour
  bool interrupted = false;   // BedOptions::stop said stop: the partial pour is saved, `world` is not a bed
};

using ProgressFn = std::function<void(const std::string& phase, double fraction)>;

struct BedOptions {
  ProgressFn progress;
  double checkpoint_seconds = 0;  // wall seconds between saves of a partial pour (0 = none on a timer)
  std::function<bool()> stop;     // polled between settle chunks: true = save the pour and return
};

// The key of the bed cache for this scene.
std::string bed_cache_key(const Scene& s);
std::string bed_cache_dir(const Scene& s);
// The cached bed's file (cache_dir/bed-KEY.state).
std::string bed_cache_path(const Scene& s);
// Where a partial pour of this scene is saved (in the cache folder, cache on or off).
std::string bed_partial_path(const Scene& s);

// Lattice positions and orientations of the clumps (no overlaps), deterministic for run.seed.
void insert_clumps(const Scene& s, const CaseParams& c, World& world);

// Fills `world` (built with build_model, no clumps yet) with the settled bed, from the cache
// when it holds one. The blade is down (edge at z = 0) at its start position.
BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const ProgressFn& progress = {});
BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const BedOptions& options);

// Mean kinetic energy (translation + rotation) per clump, J.
double kinetic_energy_per_clump(const Model& m, const State& st);

}  // namespace spreadlab::scene
