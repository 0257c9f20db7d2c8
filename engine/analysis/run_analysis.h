// `spreadlab analyze RUNDIR`: every analysis of analysis.md on what a run directory holds.
//
// RUNDIR/summary.json must give (the contract the run writer fills):
//   "D"             clump diameter scale D (m)                      required
//   "gap_over_D"    blade gap delta / D                             required
//   "speed"         blade speed U (m/s); t0 = D / U                 required
//   "width_over_D"  periodic width of the domain / D                required
//   "critical_gap_over_D"  delta_c / D                              optional, default 1.0
//   "analysis_window": {"x_from_over_D", "x_to_over_D",             optional (warning; then the
//                       "t_start", "t_end"}  (x over D; t in s)      whole layer and series)
// Inputs read when present (a missing one is skipped with a warning line):
//   layer.csv (A3 volume, A4, A5, A9, A8), flow.csv (A6), wake.csv (A7),
//   profile_before.csv (A1), profile_under.csv (A2), heap.csv, heap_initial.csv (A8).
// Output RUNDIR/analysis/: summary.json (every headline number), a CSV per analysis, a PNG
// per figure, patch_map.png. Nothing is written when an input is bad (InputError).
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/outputs.h"

namespace spreadlab::analysis {

struct RunInfo {
  double D = 0, gap_over_D = 0, speed = 0, width_over_D = 0, critical_gap_over_D = 1.0;
  bool has_window = false;
  double x_from_over_D = 0, x_to_over_D = 0, t_start = 0, t_end = 0;
  double t0() const { return D / speed; }
};

// Parses RUNDIR/summary.json's keys above; InputError naming the file and key.
RunInfo parse_run_info(const nlohmann::json& j, const std::string& name);

// Computes everything; files are named relative to RUNDIR/analysis/.
OutputSet analyse_run(const std::string& run_dir);

}  // namespace spreadlab::analysis
