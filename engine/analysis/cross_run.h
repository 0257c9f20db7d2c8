// Cross-run analyses for a sweep (gaps, speeds, seeds): given the analysis summaries of several
// runs (RUNDIR/analysis/summary.json as analyse_run writes them), the A3 fit
// V_pt = a (delta - delta_c) with delta_c/D and R^2 (fig12_deposit_vs_gap.png), and the curves of
// all runs on one plot: A1/A2 profiles (fig09/fig10), A5 patch frequency and probability by
// length (fig14/fig15), A6 jam frequency by survival time with the exponential fits (fig16).
// Keys read from each summary: "gap_over_D", "A3_deposit"."deposited_volume_m3",
// "A4_A5_A9_patches"."frequency_hz_by_length" / "probability_by_length" / "legends_x_over_D",
// "A6_jams"."frequency_hz_by_duration" / "exp_fit" / "poisson_baseline",
// "A1_before_blade"."profile", "A2_under_blade"."profile" (each part optional).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/outputs.h"

namespace spreadlab::analysis {

// Files: sweep_summary.json, deposit_vs_gap.csv and the figures; warnings for missing parts.
OutputSet cross_run_analysis(const std::vector<nlohmann::json>& run_summaries);

// Reads RUNDIR/analysis/summary.json of each run dir (InputError when one is missing or bad).
std::vector<nlohmann::json> read_run_summaries(const std::vector<std::string>& run_dirs);

}  // namespace spreadlab::analysis
