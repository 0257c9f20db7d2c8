// The statistical power of a diagnosis design against each candidate effect: before anyone
// blames the diagnosis (or measures), how large is the trace an effect at strength s leaves in
// data of this tier, against the noise of the design, and how many seeds would make it
// detectable?
//
// Per effect strength: N replicate seeds of the baseline and of the scene with the effect, at
// each condition (seeds 200000 + r: neither the model's nor the self-test truth's). Per
// observation point i (observable, condition, profile point) present in every run:
//   d_i^2 = (mean_effect - mean_base)^2 - v_i (2 / N)   the unbiased estimate of the squared
//                                                        shift (v_i: the pooled variance of one run)
//   sigma_i^2 = se_T^2 + meas^2 + v_i / R               the design's sigma: the truth's standard
//     error se_T = max(sqrt(v_i / T), f |m|) over T truth seeds (f = kTruthRelFloor, as
//     combine_runs floors it), the measurement noise meas = max(noise |m|, se_T / 2) (as
//     synthetic_observations adds it), and the model's v_i / R over R seeds per response point
//   S = sum_i d_i^2 / sigma_i^2, with its standard error sqrt(sum (4 d_i^2 tau_i^2 + 2 tau_i^4)
//     / sigma_i^4), tau_i^2 = 2 v_i / N (the points taken as independent)
// against S* = detectable_signal2(n, P) of stats.h (the signal at which the BIC test against the
// baseline passes with power P). The points of one run are correlated (a profile's points, the
// deposited volume and the solid fraction), so the standard error is a lower bound of S's
// uncertainty. "Seeds needed" is the least k with S(k) >= S* when T = R = k (none: not within
// max_seeds); "at least" is the least k with S(k) + 1.645 se(k) >= S*, the fewest seeds that
// could do it given these runs (a one-sided 95 % bound; an effect whose shift these runs do
// not resolve gets a small S with a wide error, so only this bound says something about it).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/gap/diagnose.h"
#include "engine/gap/effects.h"
#include "engine/gap/observations.h"
#include "engine/gap/simulator.h"
#include "engine/scene/scene.h"

namespace spreadlab::gap {

struct PowerDesign {
  int truth_replicates = 2;  // T: seeds behind each "real" observation (the self-test's default)
  int replicates = DiagnoseOptions{}.replicates;  // R: seeds per response point (diagnose's default)
  double noise_rel = 0.03;   // the measurement noise (the self-test's default)
  double power = 0.8;        // P of the detection limit
  // the observables the data hold (empty: every one the runs give), as the self-test's
  // --observables: at the fast tier by default all but the heap angle and the velocities behind
  // the blade (default_selftest_observables)
  std::vector<std::string> observables;
};

struct PointShift {
  std::string key;            // Observation::key()
  double base = 0, effect = 0;  // means
  double sd = 0;              // pooled sd of one run
  double shift2 = 0;          // unbiased estimate of the squared shift (may be < 0)
  double sigma = 0;           // the design's sigma
  double tau2 = 0;            // variance of the estimated shift, v (1/N_base + 1/N_effect)
};

struct PowerEstimate {
  int n_points = 0, seeds_base = 0, seeds_effect = 0;
  double signal2 = 0, signal2_se = 0;  // S at the design, and its standard error
  double signal2_limit = 0;            // S*
  double signal2_infinite_seeds = 0;   // S with T = R = infinity (the floors alone)
  int seeds_needed = -1;               // least T = R = k reaching S* (-1: none up to max_seeds)
  int seeds_needed_at_least = -1;      // least k with S(k) + 1.645 se(k) >= S* (-1: none)
  struct AtSeeds {
    int k = 0;
    double signal2 = 0, se = 0;
  };
  std::vector<AtSeeds> at_seeds;       // S and its se with T = R = k, k = 2, 3, 5, 10, 20, 50
  std::vector<PointShift> points;
};

// From replicate runs of the baseline and of the effect (each a list over seeds and conditions).
// Points missing from any run are left out. max_seeds bounds the search for seeds_needed.
PowerEstimate estimate_power(const std::vector<RunObservables>& base, const std::vector<RunObservables>& effect,
                             const PowerDesign& design, int max_seeds = 1000);

struct PowerOptions {
  std::vector<const Effect*> effects;           // empty = the default candidates
  std::vector<std::pair<std::string, std::vector<double>>> strengths;  // effect -> strengths (else the defaults)
  int seeds = 8;
  std::vector<double> gaps{1.5, 2.5};           // the self-test's calibration gaps
  double speed = 0.08;
  // the default strengths: the ends of the self-test's draw, this fraction and all of the way
  // from the baseline to the far end of the range (discrete effects: their other value)
  double min_fraction = 0.5;
  PowerDesign design;
};

// The strengths a power study tries for e by default (the self-test's draw interval's ends).
std::vector<double> default_power_strengths(const scene::Scene& base, const Effect& e, double min_fraction);

struct PowerStudy {
  nlohmann::json json;  // power.json
  std::string markdown; // power.md
};

PowerStudy power_study(const scene::Scene& base, const PowerOptions& opts, Simulator& sim);

}  // namespace spreadlab::gap
