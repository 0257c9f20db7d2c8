// `spreadlab validate RUN_OR_SWEEP_DIR... --findings FILE --out DIR`: the paper's findings checked
// one by one against analysed runs (see engine/analysis/validation.h for the verdict rules).
// Writes DIR/validation.md and DIR/validation/ (validation.json with every number, values.csv,
// findings.csv, deposit.csv, the figures it links, and the archive validation/runs/<label>/ of
// every run's inputs), so that docs/validation.md is regenerated, with new runs added, by
//   spreadlab validate docs/validation/runs [SWEEP_DIR...] --findings shared/reference/paper-findings.json --out docs
// The prose of the "Investigation of disagreements" section of an existing DIR/validation.md is
// kept. Bad input (a run without analysis/summary.json, a bad findings file): exit 2, nothing written.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "engine/analysis/csv.h"
#include "engine/analysis/validation.h"
#include "engine/util/atomic_file.h"

namespace {

struct ValidateArgs {
  std::vector<std::string> dirs;
  std::string findings, out;
};

void run_validate(const ValidateArgs& a) {
  namespace an = spreadlab::analysis;
  const nlohmann::json findings = an::read_json_input(a.findings);
  std::vector<std::string> warnings;
  const auto runs = an::load_validation_inputs(a.dirs, &warnings);
  std::string cmd = "spreadlab validate";
  for (const auto& d : a.dirs) cmd += " " + d;
  cmd += " --findings " + a.findings + " --out " + a.out;
  const std::string md = a.out + "/validation.md";
  const std::string prose = std::filesystem::is_regular_file(md) ? an::carry_prose(an::read_text_file(md)) : "";
  auto out = an::validation_outputs(runs, findings, a.findings, cmd, prose);
  warnings.insert(warnings.end(), out.warnings.begin(), out.warnings.end());
  for (const auto& w : warnings) std::fprintf(stderr, "spreadlab: %s\n", w.c_str());
  spreadlab::make_dirs(a.out + "/validation");
  out.write(a.out);
  std::map<std::string, int> v;
  for (const auto& f : out.files)
    if (f.name == "validation/validation.json") v = nlohmann::json::parse(f.bytes)["verdicts"].get<std::map<std::string, int>>();
  std::printf("validate: %zu runs, %d agree, %d partly, %d disagree, %d not measured -> %s\n", runs.size(),
              v["agree"], v["partly"], v["disagree"], v["not measured"], md.c_str());
}

void add_validate_command(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* c = app.add_subcommand("validate", "Check the paper's findings against analysed runs: DIR/validation.md + DIR/validation/");
  c->add_option("dirs", a->dirs, "run directories (with analysis/summary.json), sweep directories (with sweep.json) and report archives (DIR/validation/runs)")->required();
  c->add_option("--findings", a->findings, "findings file, e.g. shared/reference/paper-findings.json")->required();
  c->add_option("--out", a->out, "output folder (validation.md and validation/)")->required();
  c->callback([a] { run_validate(*a); });
}

const spreadlab::app::CommandRegistrar reg("validate", &add_validate_command);

}  // namespace
