// Analysis A6 of analysis.md: jamming events from the mass flow through the gap (flow_csv.h).
//
// Windows: the flow file's windows, merged k at a time into the analysis window w
// (window_over_t0 * t0, default 0.01 t0; it must be an integer multiple of the file's median
// window, within 0.1 %; a trailing incomplete group is dropped). A jam is a maximal run of
// consecutive windows with zero mass; its survival time dt_j = t_end(last) - t_start(first).
// Runs that touch the start or the end of the series are CENSORED: their true length is
// unknown (the run's start, e.g. before the flow is established, or its end is unseen), so they
// are listed in censored_jams and left out of n_jams, the histogram, the fit and the long-jam
// count. Frequency per duration bin (bin_over_t0, default 0.05 t0; a duration d falls in bin
// floor(d / b + 1e-6)) = N_j / t, t = the series' length (its spreading time).
// Exponential fit f = A exp(-dt / tau): least squares on ln f against the bin centre, weighted by
// the counts, over non-empty bins (needs two; absent when fewer or when f does not decay).
// Poisson baseline: independent crossings at rate lambda; a window is empty with probability
// q = exp(-lambda w); the expected number of complete (uncensored) zero runs of exactly n
// windows in a series of N windows is (N - n - 1) p^2 q^n, p = 1 - q. lambda = sum(count) / t
// when the file has a count column ("count"), else the rate whose q is the observed fraction of
// empty windows ("occupancy", lambda = -ln(q) / w). Long jams: dt_j >= long_jam_over_t0 t0
// (default 0.2).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/flow_csv.h"

namespace spreadlab::analysis {

struct JamParams {
  double t0 = 0.0;                // s, required
  double window_over_t0 = 0.01;
  double long_jam_over_t0 = 0.2;
  double bin_over_t0 = 0.05;
};

struct Jam {
  double t_start = 0.0;
  double duration_s = 0.0;
  int windows = 0;
};

struct DurationBin {
  double lo_over_t0 = 0.0, hi_over_t0 = 0.0;
  double count = 0.0;  // measured: integer; baseline: expected value
  double hz = 0.0;
};

struct ExpFit {
  double A = 0.0;    // value at x = 0
  double tau = 0.0;  // decay length, same unit as x
  int points = 0;
};

struct JamResult {
  JamParams params;
  double window_s = 0.0;
  int merge = 1;        // file windows per analysis window
  int n_windows = 0;
  int n_zero_windows = 0;
  double spread_time_s = 0.0;
  std::vector<Jam> jams, censored;
  double max_duration_over_t0 = 0.0;
  std::vector<DurationBin> histogram;
  std::optional<ExpFit> exp_fit;  // A in Hz, tau in t0
  int n_long = 0;
  // Poisson baseline
  std::string rate_method;
  double rate_per_s = 0.0;   // may be +inf (no empty window: occupancy cannot tell)
  double q_empty = 0.0;
  std::vector<DurationBin> baseline;  // same bins as histogram
  double baseline_long = 0.0, baseline_total = 0.0;
};

// Weighted least squares of ln y on x (points with y > 0 and weight > 0).
std::optional<ExpFit> fit_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                      const std::vector<double>& weight);

// Expected number of complete zero runs of exactly n windows among N independent windows, each
// empty with probability q: (N - n - 1) (1 - q)^2 q^n for 1 <= n <= N - 2, else 0.
double poisson_expected_runs(int N, double q, int n);

// Throws InputError for bad parameters (t0 <= 0, a window not a multiple of the file's, ...).
JamResult analyse_jams(const FlowSeries& flow, const JamParams& p);

// jams.json as interfaces.md shows, plus extra keys (censored_jams, n_censored_jams, merge,
// n_windows, spread_time_s, excess over the baseline, rate_method, ...).
nlohmann::json jams_json(const JamResult& r);
// t_start,duration_s,duration_over_t0,windows,censored
std::string jams_csv(const JamResult& r);
// lo_over_t0,hi_over_t0,count,hz,baseline_count,baseline_hz,excess_hz
std::string jam_histogram_csv(const JamResult& r);

}  // namespace spreadlab::analysis
