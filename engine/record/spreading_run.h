// The spreading run, from a scene to a complete run directory (interfaces.md):
//   bed (cache or pour + settle) -> lift the blade to the gap -> move at U until the layer is
//   laid -> layer.csv, heap.csv, flow.csv, wake.csv, profile_*.csv, snapshots/, summary.json.
// Checkpoints every output.checkpoint_minutes of wall time and on SIGINT/SIGTERM; --resume
// continues from RUNDIR/checkpoint.bin to the bit-identical final state. The pour checkpoints
// itself the same way (scene::make_bed: the bed cache's .partial file), and the same command
// continues it. Every file is written atomically.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/scene/scene.h"

namespace spreadlab::record {

struct RunOptions {
  std::string out_dir;
  int threads = 0;             // 0 = the scene's run.threads (0 = all cores)
  bool resume = false;
  bool progress = true;        // progress bar on a terminal, plain lines otherwise
  int64_t stop_after_steps = -1;  // tests: behave as if interrupted after this many steps
};

struct RunResult {
  nlohmann::json summary;      // what summary.json holds
  bool interrupted = false;    // a checkpoint was written and the run stopped early
};

RunResult run_spreading(const scene::Scene& scene, const RunOptions& opts);

// Set by the SIGINT/SIGTERM handler that run_spreading installs while it runs.
bool stop_requested();

}  // namespace spreadlab::record
