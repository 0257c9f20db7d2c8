// spreadlab import lammps DUMPDIR --scene SCENE.toml --out RUNDIR [--set KEY=VALUE]...
// LAMMPS dumps of an exported deck -> a spreadlab run directory (engine/record/lammps.h).
#include <cstdio>

#include "app/commands.h"
#include "engine/record/lammps.h"
#include "engine/scene/scene.h"

namespace spreadlab::app {
namespace {

struct ImportArgs {
  std::string dumps, scene, out;
  std::vector<std::string> sets;
};

void add_import(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("import", "read another engine's run: `import lammps DUMPDIR --scene SCENE --out RUNDIR`");
  cmd->require_subcommand(1);
  auto a = std::make_shared<ImportArgs>();
  CLI::App* l = cmd->add_subcommand(
      "lammps", "LAMMPS dumps of a deck from `export lammps` -> a run directory (layer, flow, wake, snapshots)");
  l->add_option("DUMPDIR", a->dumps, "the deck folder (or its dump/ folder) after the LAMMPS run")->required();
  l->add_option("--scene", a->scene, "the scene file the deck was exported from")->required();
  l->add_option("--set", a->sets, "the --set values of the export, KEY=VALUE (repeatable)");
  l->add_option("--out", a->out, "run directory to write")->required();
  l->callback([a]() {
    scene::Scene sc = scene::Scene::load(a->scene);
    for (const auto& s : a->sets) sc.set(s);
    const auto sum = record::import_lammps_run(sc, a->dumps, a->out);
    std::printf("imported %s -> %s: %lld clumps, layer mass %.4g kg (flow %.4g kg)\n", a->dumps.c_str(), a->out.c_str(),
                sum["clumps"].get<long long>(), sum["layer_mass"].get<double>(), sum["flow_mass"].get<double>());
  });
}

const CommandRegistrar reg("import", &add_import);

}  // namespace
}  // namespace spreadlab::app
