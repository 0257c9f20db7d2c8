// spreadlab export lammps SCENE.toml --out DIR [--set KEY=VALUE]... [--dump-every N]
// The scene's case as a LAMMPS input deck (engine/record/lammps.h, docs/lammps.md).
#include <cstdio>

#include "app/commands.h"
#include "engine/record/lammps.h"
#include "engine/scene/scene.h"

namespace spreadlab::app {
namespace {

struct ExportArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  int dump_every = 0;
};

void add_export(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("export", "write a case for another engine: `export lammps SCENE --out DIR`");
  cmd->require_subcommand(1);
  auto a = std::make_shared<ExportArgs>();
  CLI::App* l = cmd->add_subcommand(
      "lammps", "a LAMMPS input deck (GRANULAR + RIGID) of the scene's case, from spreadlab's poured bed");
  l->add_option("scene", a->scene, "scene file (TOML)")->required();
  l->add_option("--out", a->out, "deck folder: in.spreadlab, data.spreadlab, bodies.spreadlab, spreadlab-lammps.json, dump/")
      ->required();
  l->add_option("--set", a->sets, "override a scene key, KEY=VALUE (repeatable)");
  l->add_option("--dump-every", a->dump_every, "steps between body dumps (default: the flow window)")
      ->check(CLI::NonNegativeNumber);
  l->callback([a]() {
    scene::Scene sc = scene::Scene::load(a->scene);
    for (const auto& s : a->sets) sc.set(s);
    record::LammpsExportOptions o;
    o.dump_every = a->dump_every;
    const auto man = record::export_lammps_deck(sc, a->out, o);
    std::printf("exported %s: %lld clumps, %lld spheres, %lld steps of %.3g s, bodies dumped every %d steps\n"
                "  run: cd %s && mpirun -np 2 lmp -in in.spreadlab\n"
                "  then: spreadlab import lammps %s --scene %s --out RUNDIR\n",
                a->out.c_str(), man["clumps"].get<long long>(), man["spheres"].get<long long>(),
                man["steps"].get<long long>(), man["dt"].get<double>(), man["dump_every"].get<int>(), a->out.c_str(),
                a->out.c_str(), a->scene.c_str());
  });
}

const CommandRegistrar reg("export", &add_export);

}  // namespace
}  // namespace spreadlab::app
