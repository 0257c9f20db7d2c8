// The diagnosis of gap-diagnosis.md: localise (z per observation at the baseline, groups by
// observable, condition and region, a gap map), attribute (per effect: its response from a few
// simulated strengths, the fitted strength with a delta chi^2 = 1 interval, chi^2, BIC and
// weight; confounded effects named), shrink (the best effect re-simulated at its fitted strength:
// chi^2 before/after on calibration and withheld data; over-fitting flagged).
//
// Noise model: the baseline runs `baseline_replicates` (>= 2) seeds per condition and each effect
// strength `replicates`; their within-group spread, per condition and shrunk toward the pool over
// the conditions, gives each observation's simulation standard deviation, used (divided by sqrt
// of the number of replicates) as sigma_sim for every model point of that observation.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/outputs.h"
#include "engine/gap/effects.h"
#include "engine/gap/observations.h"
#include "engine/gap/simulator.h"
#include "engine/scene/scene.h"

namespace spreadlab::gap {

struct DiagnoseOptions {
  std::vector<const Effect*> effects;  // empty = all
  // seeds per effect grid point, per confirmation and per shrink point. 5 since session 15: on
  // the same truths 5 seeds named 13 of 20 trials against 3 seeds' 11 (seeds 8 and 10), and a
  // fresh seed 11 cold named 7 of 10 in 18.3 minutes. (Session 9: 2 seeds left the contact
  // effects' fitted strengths biased low, 3 of 10 named; 3 seeds 4. Session 2: 1 seed 7 of 10,
  // 2 seeds 8 of 10 on the development seed.)
  int replicates = 5;
  int baseline_replicates = 3;         // seeds of the baseline (noise estimate), >= 2 (3: two degrees of freedom)
  int grid_points = 2;                 // strengths per effect besides the baseline's
  std::string withhold;                // "gap_over_D=2.5,3.0" | "speed=..." | "observable=a,b"; "" = default
  long long seed = 1;                  // first replicate seed
  bool resimulate_shrink = true;       // false: shrink from the interpolated response only
  double confound_correlation = 0.9;
  // Near-ties of the fit: a candidate whose interpolated calibration chi^2 is within this of the
  // blamed effect's (both one strength parameter, so delta chi^2 = delta BIC = delta AIC) is
  // reported as not distinguished from it, whatever its signature's correlation: the data
  // support both about equally (Burnham & Anderson's delta < 2 rule). Candidates whose fit
  // failed confirmation, or that do not beat the baseline, are never tied. <= 0 turns it off.
  double tie_delta_chi2 = 2.0;
  // ... or within this many standard deviations of the difference's own noise, whichever is
  // larger: each response is a mean of a few seeds, so each candidate's chi^2 scatters by
  // sqrt(sum 4 (y - m)^2 e^2 / S^4) (e: the response's sigma_sim, S^2 = sigma^2 + e^2), and a
  // difference of ~20 between two 5-seed responses can be noise (the worked case of session
  // 16: cohesion, the cause, 19.5 behind rolling resistance with a sd of the difference 14.7).
  // 1 since session 16 (a difference within its own one-sigma noise is not evidence; on the
  // cached self-tests of seeds 8, 10-14: 51 of 60 named against 48, the blamed set 1.5 effects
  // on average against 1.2, 34 named alone against 37). <= 0: the fixed delta alone.
  double tie_sigmas = 1.0;
  // How the simulation variance of an observable is shared over the conditions (stats.h
  // shrunk_variance): each condition's own, shrunk toward the pool of all conditions (weighted
  // by degrees of freedom) worth this many degrees of freedom. inf: the pool alone (C (B - 1)
  // degrees of freedom from the baseline instead of B - 1 per point; before session 18); 0: each
  // condition's own. 10 since session 18: the scatter follows the gap (the fast tier's layer
  // height scatters 2.7x more at 1.5 D than at 2.5 D), and one pooled sd over-weighted the
  // narrow gap in the fit (the worked case blamed rolling resistance); a calibration condition
  // has ~100 degrees of freedom from the responses and keeps its own, a withheld one has its
  // baseline's B - 1 and stays near the pool.
  double noise_pool_dof = 10;
  // true: sigma_real of an observation that gives its repeats n is raised to the model's seed
  // scatter sd / sqrt(n) where smaller (diagnose.cpp: the two-sample reasoning). Off by default
  // (session 18): sd pools every response, and strong effects scatter more than the baseline,
  // so the floor over-states the real mean's error; on the self-tests of seeds 1, 14, 15 the
  // silent truths' (stiffness, base friction) calibration chi^2 per point fell from 0.89 (the
  // data's own sigma: calibrated) to 0.70, fewer withheld gaps were beyond noise (seed 1: 5
  // against 8), and 24 of 30 were named against 26.
  bool real_sampling_floor = false;
  // The noise also pools the replicates of every response grid point (each effect strength at
  // each calibration condition), weighted by degrees of freedom: ~30x the baseline's degrees of
  // freedom on the fast tier. false: the baseline's seeds alone (before session 10).
  bool noise_from_responses = true;
  // Leading candidates re-simulated at their fitted strengths before one is blamed (0 = blame
  // the best interpolated fit unconfirmed); only with resimulate_shrink. 2 since session 19 (3
  // before): with "best" every one of them is re-simulated, and on the self-tests of seeds 1, 8,
  // 14, 15 the third blamed 3 of 40 trials, with the same count named (33) either way and the
  // cold 10-trial self-test at 3 took 28.5 minutes (489 simulations) against the 30;
  // in the worked case the cause is the second.
  int confirm_candidates = 2;
  // How the confirmation picks: "first" blames the first confirmed candidate in BIC order;
  // "best" re-simulates every leading candidate (up to confirm_candidates, each beating the
  // baseline on its interpolated fit) and blames the confirmed one with the lowest
  // re-simulated misfit. "best" since session 19: the interpolated fit is a screening between
  // few-seed grid points (cohesion's are x 2.83 and x 8), and on the worked case with 4 and 6
  // real repeats per gap it ranked rolling resistance first (interpolated chi^2 81.7 against
  // cohesion's 119.9) although re-simulated at their fitted strengths cohesion fits better (89.4
  // against 155.8; 72.7 against 129.3 with 6 repeats, truth x 6.3 inside [4.99, 6.63]); "first"
  // blamed rolling resistance with every number of repeats tried. On the self-tests of seeds 1,
  // 8, 14, 15 (the same truths and responses) "best" named 33 of 40 against "first"'s 34, the
  // medians of the withheld shrink 74, 83, 36, 17 % against 74, 83, 36, 24 % (3 candidates; 2:
  // the same counts, 74, 83, 35, 19 %), at the cost of the confirmations "first" skips (up to
  // one more of 10 runs per trial with 2 candidates). (Session 9, an older method: "best"
  // named 2 of 10 against 3.)
  std::string confirm_rule = "best";
  // > 0: the attribution (strength fit, BIC, confirmation) ranks by Huber's misfit with this k
  // instead of chi^2 (stats.h misfit); localisation and shrink stay plain chi^2.
  double huber_k = 0;
  // true: the attribution ranks by Student's t misfit (stats.h Misfit) instead of chi^2, each
  // point's nu from the degrees of freedom behind its real sigma (the observation's sigma_dof)
  // and its simulated sigma (the noise model's), so that a sigma from few repeats counts as the
  // estimate it is; localisation and shrink stay plain chi^2. Off (session 19): on seed 1's
  // self-test 8 of 10 named, 68 %, against chi^2's 10 of 10, 74 %; on the worked case no change
  // (sigma_sim dominates its deciding point, so nu is large there).
  bool student_t = false;
};

// What the withheld split chose, per observation.
std::vector<bool> withheld_mask(const Observations& o, const std::string& spec, std::string* description);

struct Diagnosis {
  nlohmann::json report;        // gap_report.json
  std::string markdown;         // report.md
  analysis::OutputSet files;    // gap_report.json, report.md, gap_map.png, attribution.png
  std::string best_effect;      // "none" when no effect beats the baseline
  double best_strength = 0;
  std::vector<std::string> confounded_with;  // signature-alike or near-tied effects (report["confounding"] says which)
};

// Validates every condition against the scene (InputError for one it cannot run), then runs.
Diagnosis diagnose(const Observations& real, const scene::Scene& base, const DiagnoseOptions& opts, Simulator& sim);

// The scene of one condition and seed.
scene::Scene condition_scene(const scene::Scene& base, double gap_over_D, double speed, long long seed);
// Checks the scene can run this condition (keys in range, geometry fits); InputError otherwise.
void check_condition(const scene::Scene& base, double gap_over_D, double speed, const std::string& where);

// Observations -> the simulated mean and sd at each observation from replicate runs
// (missing values are NaN).
void sim_stats(const Observations& o, const std::vector<RunObservables>& runs, std::vector<double>& mean,
               std::vector<double>& sd, std::vector<int>* count = nullptr);

}  // namespace spreadlab::gap
