// `spreadlab validate`: the paper's findings (shared/reference/paper-findings.json) checked one by
// one against analysed runs, with an automatic verdict per finding by a stated criterion.
//
// The logic is pure: run summaries (RUNDIR/analysis/summary.json as analyse_run writes them, plus
// the run's own summary.json for the conditions) and the findings JSON give a ValidationResult,
// which is turned into text (validation.md, validation.json, CSVs). Only load_validation_inputs
// and validation_outputs touch files or draw plots.
//
// Runs are grouped by gap_over_D; the seeds at one gap give n, mean, standard deviation (n - 1)
// and min-max of every quantity, and a verdict is made on the per-gap means. Each finding is a
// list of checks (pass / partial / fail / not measured); its verdict:
//   not measured  every check is not measured (the inputs lack what it needs; never guessed)
//   agree         every check passes
//   disagree      no check passes or is partial (among the measured ones)
//   partly        otherwise, including "all measured checks pass but some are not measured"
// The criteria and their tolerances are in validation.cpp (kTol) and are written into the report
// next to each verdict.
#pragma once
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/deposit_fit.h"
#include "engine/analysis/outputs.h"

namespace spreadlab::analysis {

// One analysed run as read from its directory.
struct ValidationRun {
  std::string dir;             // as shown in the report
  std::string analysis_name;   // path of analysis/summary.json, named in messages
  nlohmann::json analysis;     // RUNDIR/analysis/summary.json
  nlohmann::json run;          // RUNDIR/summary.json (null when absent)
  std::string scene_name;      // RUNDIR/scene.toml ("" when absent)
  std::string scene_text;
  std::set<std::string> figures;  // PNG file names present in RUNDIR/analysis/
  std::string archived_from;      // RUNDIR/archive.json's "archived_from" ("" for a live run)
  std::string label;              // its folder in the report's archive (archive_label when "")
};

// The run's folder name in the report's archive, FIG_DIR/runs/<label>/: "gap1.5-seed1-7c826b80"
// (gap, seed, the first 8 hex digits of the state hash; parts that are absent are left out).
// The archive holds what the report is made from (summary.json, scene.toml, analysis/summary.json
// and the figures the report shows), so that `spreadlab validate FIG_DIR/runs ...` regenerates it
// after the run directories are gone, and runs of later sessions add to it.
std::string archive_label(const ValidationRun& r);

struct Stat {
  int n = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // sd: sample standard deviation, 0 when n = 1
};
Stat stat_of(const std::vector<double>& v);

enum class CheckStatus { pass, partial, fail, not_measured };
enum class Verdict { agree, partly, disagree, not_measured };
const char* to_string(CheckStatus s);
const char* to_string(Verdict v);
// The combination rule of the header comment.
Verdict combine(const std::vector<CheckStatus>& checks);

struct Check {
  std::string what;    // the sub-claim and its tolerance, e.g. "at 1.5 D: |u_x/U - 0.86| <= 0.1"
  CheckStatus status = CheckStatus::not_measured;
  std::string detail;  // the measured value(s) it was decided on
};

// A measured quantity at each gap: the per-run values (with the run dirs) and their spread.
struct GapValues {
  double gap_over_D = 0;
  std::vector<double> values;
  std::vector<std::string> runs;
  Stat stat;
};
struct Quantity {
  std::string name, unit;
  std::vector<GapValues> by_gap;  // increasing gap; only gaps that have a value
  const GapValues* at(double gap_over_D) const;
};

struct FindingResult {
  int id = 0;
  std::string analysis, text;
  std::string paper;      // the paper's value(s) in words, from the findings file
  std::string criterion;  // the rule, with tolerances
  std::vector<Check> checks;
  Verdict verdict = Verdict::not_measured;
  std::vector<Quantity> quantities;
  std::vector<std::string> figures;  // file names under the report's figure folder
};

// A figure copied from a run's analysis folder into the report's archive.
struct FigureCopy {
  std::string source;  // RUNDIR/analysis/<file>
  std::string name;    // in the figure folder: runs/<label>/analysis/<file>
};

struct ValidationResult {
  std::vector<double> gaps;        // gaps run, increasing
  std::vector<double> paper_gaps;  // conditions.gaps_over_D of the findings file
  nlohmann::json paper_conditions;
  std::string findings_source;     // the findings file's "source"
  std::vector<nlohmann::json> runs;  // conditions of each run (dir, gap, seed, clumps, commit, ...)
  std::vector<FindingResult> findings;
  std::vector<FigureCopy> copies;
  Quantity deposit;                       // A3: V_pt of every run, by gap
  std::optional<DepositFit> deposit_fit;  // A3 over the per-gap means
  std::vector<std::string> warnings;
};

// Checks the findings file (ids 1-15 each at most once, their analysis and reference values);
// InputError "NAME: findings[i] (id N): ..." naming the finding and key.
void check_findings(const nlohmann::json& findings, const std::string& name);

// InputError for a run summary without a numeric gap_over_D or with a key of the wrong type.
ValidationResult validate_runs(const std::vector<ValidationRun>& runs, const nlohmann::json& findings,
                               const std::string& findings_name);

// validation.md. Figures are linked as FIG_DIR/<name> when in `available`, else marked missing;
// `prose` is kept inside the "Investigation of disagreements" section (see carry_prose).
std::string validation_markdown(const ValidationResult& r, const std::set<std::string>& available,
                                const std::string& fig_dir, const std::string& command_line,
                                const std::string& prose);
nlohmann::json validation_json(const ValidationResult& r);
std::string validation_values_csv(const ValidationResult& r);    // finding,quantity,unit,gap_over_D,n,mean,sd,min,max
std::string validation_findings_csv(const ValidationResult& r);  // id,analysis,verdict,checks_passed,checks
std::string validation_deposit_csv(const ValidationResult& r);   // run,gap_over_D,seed,deposited_volume_m3

// The lead's prose between the markers of an earlier validation.md ("" when none), so that
// regenerating the report keeps it.
std::string carry_prose(const std::string& old_markdown);

// A JSON file; InputError naming it when missing or invalid.
nlohmann::json read_json_input(const std::string& path);

// Reads each directory: a sweep (DIR/sweep.json: its runs' DIR/<dir>/), a run
// (DIR/analysis/summary.json) or a report's archive (DIR/*/archive.json: each archived run).
// InputError naming the file for a missing or bad one; a sweep's run without an analysis is
// skipped with a warning. A run met twice (the same folder, or the same archive label and state
// hash, e.g. a live run and its archived copy) counts once, with a warning for the copy; each run
// gets its archive label, made unique.
std::vector<ValidationRun> load_validation_inputs(const std::vector<std::string>& dirs,
                                                  std::vector<std::string>* warnings);

// Everything under OUT: validation.md and FIG_DIR/ (validation.json, the CSVs, the drawn
// cross-gap PNGs, and the archive FIG_DIR/runs/<label>/ of every run with the figures it gives). Draws with gnuplot; a figure that cannot be drawn is a warning.
OutputSet validation_outputs(const std::vector<ValidationRun>& runs, const nlohmann::json& findings,
                             const std::string& findings_name, const std::string& command_line,
                             const std::string& prose);

}  // namespace spreadlab::analysis
