// `spreadlab analyze RUNDIR`: every analysis of analysis.md on a run directory, into
// RUNDIR/analysis/ (see engine/analysis/run_analysis.h for what it reads).
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "engine/analysis/run_analysis.h"

namespace {

void add_analyze_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("analyze", "All analyses (A1-A9) of a run directory into RUNDIR/analysis/");
  c->add_option("RUNDIR", *dir, "run directory (summary.json, layer.csv, flow.csv, wake.csv, ...)")->required();
  c->callback([dir] {
    auto out = spreadlab::analysis::analyse_run(*dir);
    for (const auto& w : out.warnings) std::fprintf(stderr, "spreadlab: %s\n", w.c_str());
    out.write(*dir + "/analysis");
    std::printf("analyze: %zu files -> %s/analysis\n", out.files.size(), dir->c_str());
  });
}

const spreadlab::app::CommandRegistrar reg("analyze", &add_analyze_command);

}  // namespace
