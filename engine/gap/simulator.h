// The simulations of a diagnosis go through this interface, so that tests inject analytic
// responses and the CLI runs the real engine. A batch is a list of complete scenes (condition,
// effect strength and seed already set); the simulator returns their observables in order.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/batch/scheduler.h"

#include "engine/gap/observations.h"
#include "engine/scene/scene.h"

namespace spreadlab::gap {

class Simulator {
 public:
  virtual ~Simulator() = default;
  // `what` names the batch for progress lines ("baseline", "responses", "shrink").
  virtual std::vector<RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string& what) = 0;
  // Simulations actually run (not from a cache) so far.
  virtual int runs_done() const { return 0; }
};

// The engine: each scene runs as `spreadlab run SCENE --out DIR --threads T`, one task of the
// scheduler (engine/batch: child processes of this executable, `jobs` at a time, by default;
// or a Slurm job array), then its analyses; results are cached in cache_dir/<scene hash>/
// (observables.json + the run directory), so re-runs are free. Progress lines with an ETA go
// to stderr.
class EngineSimulator : public Simulator {
 public:
  EngineSimulator(std::string exe, std::string cache_dir, int jobs, int threads_per_run = 1, bool keep_runs = true,
                  std::shared_ptr<batch::Scheduler> scheduler = nullptr);
  std::vector<RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string& what) override;
  int runs_done() const override { return runs_; }
  // The cache folder of a scene (its hash over every key).
  std::string entry_dir(const scene::Scene& s) const;

 private:
  std::string exe_, cache_;
  int jobs_, threads_;
  bool keep_;
  std::shared_ptr<batch::Scheduler> sched_;
  int runs_ = 0;
  double seconds_per_run_ = 0;  // running mean, for the ETA
};

// The running executable's path (/proc/self/exe).
std::string self_exe();

// Fidelity tiers: "fast" = a tiny periodic domain (150 clumps, 10 D layer, 8 D analysed window,
// 40 D domain) on the scene's scaled stiffness; "paper" = the scene as given. InputError on
// other names.
void apply_fidelity(scene::Scene& s, const std::string& fidelity);

nlohmann::json to_json(const RunObservables& r);
RunObservables run_observables_from_json(const nlohmann::json& j);

}  // namespace spreadlab::gap
