// The blind self-test of gap-diagnosis.md: per trial a hidden effect and strength are drawn at
// random (seeded), synthetic "real" data are made by simulating the baseline scene with that
// effect (seeds the diagnosis never uses) plus Gaussian measurement noise, and the diagnosis
// runs without being told. Scored: confusion matrix, strength recovery, withheld shrink.
// The response simulations of the candidate grid are the same in every trial (the simulator's
// cache serves them), so only the hidden-truth runs are new per trial.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/gap/diagnose.h"

namespace spreadlab::gap {

struct SelftestOptions {
  int trials = 2;
  unsigned long long seed = 1;
  // Conditions of the synthetic data; the LAST is withheld. Default: calibrate on 1.5 and 2.5 D,
  // predict 2.0 D (two calibration gaps let an effect's gap dependence enter the fit; the bed
  // is shared by every gap of a seed, so a gap costs only the spreading).
  std::vector<double> gaps{1.5, 2.5, 2.0};
  double speed = 0.08;
  // Seeds of each hidden-truth simulation: the repeats of the synthetic experiment per
  // condition. 3 named more on seed 5 (7 of 10 against 5, the same responses) but not on seed 6
  // (4 of 10), and cold it took 31.5 min (303 simulations) against the 30: 2 stays.
  int truth_replicates = 2;
  // Seeds of the hidden truth at the withheld condition (the last gap); 0 = truth_replicates.
  // The withheld data are the test of the prediction: their noise decides whether a withheld
  // gap can be told from noise at all (stats.h judge_withheld_shrink).
  int withheld_truth_replicates = 0;
  double noise_rel = 0.03;              // measurement noise: relative sd ...
  // the truth's repeatability pooled over the gaps (combine_runs' pool_spread), as `gap observe
  // --pool-spread` gives a user with few repeats per condition
  bool pool_truth_spread = true;
  DiagnoseOptions diagnose;             // effects, replicates, grid (withhold is set per trial)
  std::vector<const Effect*> hidden;    // effects that may be hidden (empty = the candidates)
  // Observables the synthetic data hold (empty = every one the runs give), as a rig measures
  // only some; the names are checked against the vocabulary.
  std::vector<std::string> observables;
  // The hidden strength is drawn between the off value and the range end, at least this far
  // from off (as a fraction of the way), so that the effect is there to be found.
  double min_fraction = 0.5;
};

struct SelftestResult {
  nlohmann::json json;  // selftest.json
  std::string markdown;
};

// The observables the self-test's synthetic rig measures by default at a fidelity tier (empty:
// every one the runs give). fast: all but heap_angle_deg and ux_under_blade. Why: at the fast
// tier's 150 clumps the heap angle is fitted to a heap ~3 D high over a few bins, and behind the
// blade (l = -7, -3, 1, 5 D) the layer is nearly at rest, so both are near-zero or sparsely
// sampled values whose seed noise the pooled sigma describes poorly; in the self-tests of
// session 15 they carried the misfit of the missed cohesion trials (point by point), and
// without them the same truths and responses named 31 of 40 trials on seeds 8, 10, 11, 12
// against 27 of 40 (docs/gap-diagnosis.md, Self-test). The diagnosis of measured data uses
// whatever the data hold; this is the self-test's rig only. paper: every observable.
std::vector<std::string> default_selftest_observables(const std::string& fidelity);

// The relative floor of the synthetic truth's standard error (combine_runs' rel_floor).
inline constexpr double kTruthRelFloor = 0.02;

// Observations from simulated runs plus measurement noise (sigma = sqrt(se^2 + noise^2)).
Observations synthetic_observations(const std::vector<RunObservables>& runs, double noise_rel, unsigned long long seed,
                                    bool pool_spread = true);

SelftestResult selftest(const scene::Scene& base, const SelftestOptions& opts, Simulator& sim,
                        const std::string& trial_dir = "");

}  // namespace spreadlab::gap
