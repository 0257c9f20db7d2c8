// The observations file of gap-diagnosis.md (real or simulated measurements) and the
// extraction of observables from a run's analyses, so simulated "reality" and real data go
// through one path.
//
//   { "description": "...",
//     "observations": [ {"observable": "jam_frequency_hz", "gap_over_D": 1.5, "speed": 0.08,
//                        "at_over_D": 1.5 (profiles only), "value": 61.0, "sigma": 4.0,
//                        "n": 3 (optional: replicates behind value), "spread": 6.9 (optional: their sd),
//                        "sigma_dof": 2 (optional: degrees of freedom of the spread sigma came from)}, ... ] }
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace spreadlab::gap {

struct ObservableInfo {
  std::string name, unit, from, region;  // region: "layer", "flow", "heap", "under_blade", ...
  bool profile = false;                  // needs at_over_D
};
const std::vector<ObservableInfo>& observables();
const ObservableInfo* find_observable(const std::string& name);
// InputError "<where>: unknown observable 'x' (known: ...)" for a name not in the vocabulary.
void check_observable_names(const std::vector<std::string>& names, const std::string& where);

struct Observation {
  std::string observable;
  double gap_over_D = 0, speed = 0;
  std::optional<double> at_over_D;
  double value = 0, sigma = 0;
  int n = 0;            // replicates behind value (0 = not given)
  double spread = 0;    // their standard deviation (0 = not given)
  // the degrees of freedom behind sigma where sigma is a spread's estimate (n - 1 for the
  // repeats' own sd; sum of (n_c - 1) over the conditions of a pooled one); 0 = not given, or
  // sigma set otherwise (a resolution, a floor): taken as exact. Read by the Student's t misfit.
  double sigma_dof = 0;
  // "observable@gap=1.5,U=0.08[,at=1.5]": identifies the point across files.
  std::string key() const;
  std::string condition() const;  // "gap=1.5,U=0.08"
  // the points whose simulation spread is pooled: one observable (and profile point) at one
  // speed, over the gaps ("coverage,U=0.08", "ux_under_blade@1,U=0.08")
  std::string noise_group() const;
};

// Keeps the items whose observable is in `only` (empty: all), as a rig that measures fewer.
void keep_observables(std::vector<Observation>& items, const std::vector<std::string>& only);

struct Observations {
  std::string description;
  std::vector<Observation> items;
};

// Parses and validates; InputError "NAME: observations[i] (observable): problem" for unknown
// observables (listing the known ones), missing/non-finite value, missing, zero or negative
// sigma, missing conditions, a profile observable without at_over_D, duplicated points.
Observations parse_observations(const nlohmann::json& j, const std::string& name);
Observations read_observations(const std::string& path);
nlohmann::json to_json(const Observations& o);
void write_observations(const std::string& path, const Observations& o);  // atomic

// Observable values of one analysed run: observable -> value (profiles: at the positions
// `profile_points` lists for them). `run_summary` is RUNDIR/summary.json, `analysis` is
// RUNDIR/analysis/summary.json; `mass_flow` (kg/s) is read by the caller from flow.csv.
struct RunObservables {
  double gap_over_D = 0, speed = 0;
  double window_s = 0;  // s, duration of the analysed window (counting resolution of the frequencies)
  std::map<std::string, double> scalar;                         // observable -> value
  std::map<std::string, std::map<double, double>> profile;      // observable -> at -> value
};
RunObservables extract_observables(const nlohmann::json& run_summary, const nlohmann::json& analysis,
                                   double mass_flow_rate, const std::string& name);
// Reads RUNDIR (runs `analyze` first when RUNDIR/analysis/summary.json is missing, or again when
// it predates A9's mean height and the window holds clumps).
RunObservables observe_run_dir(const std::string& run_dir);
// Profile positions written by `gap observe` (before: H/D; under: l/D).
const std::vector<double>& profile_points(const std::string& observable);

// The version of what observe_run_dir extracts from a run: a cached entry of an older one is
// extracted again from its run directory (simulator.cpp). 2 (session 17): the layer's mean height.
inline constexpr int kObservablesVersion = 2;

// The resolution floor of an observable's standard deviation: frequencies from counts N in a
// window T: sqrt(max(N, 1)) / T (Poisson, at least one event); lengths in whole bins; 0 else.
double resolution_sd(const std::string& observable, double value, double window_s);

// Mean and spread over replicate runs, grouped by condition (gap, speed): one observation per
// observable (and profile point) and condition; sigma = max(sd, resolution) / sqrt(n), floored
// at rel_floor |mean| and at the observable's absolute floor.
// pool_spread: sd is the root-mean-square of the per-condition sds of that observable (and
// profile point, speed) over the conditions, as an experimentalist pools a repeatability over
// all repeats: with 2 seeds a condition's own sd has one degree of freedom and is often far
// too small (found: z of 5-6 on points whose repeats happened to agree).
Observations combine_runs(const std::vector<RunObservables>& runs, double rel_floor = 0.02, bool pool_spread = false);

}  // namespace spreadlab::gap
