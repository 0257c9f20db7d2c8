// spreadlab run SCENE.toml [--out DIR] [--set KEY=VALUE]... [--threads N] [--resume]
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "engine/record/spreading_run.h"
#include "engine/scene/scene.h"

namespace spreadlab::app {
namespace {

struct RunArgs {
  std::string scene;
  std::string out;
  std::vector<std::string> sets;
  int threads = 0;
  bool resume = false;
  bool quiet = false;
  long long stop_after = -1;
};

void add_run(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "simulate a scene: bed, blade lift, spreading; writes the run directory");
  cmd->add_option("scene", args->scene, "scene file (TOML), e.g. assets/scenes/demo.toml")->required();
  cmd->add_option("--out", args->out, "run directory (default: runs/<scene name>)");
  cmd->add_option("--set", args->sets, "override a scene key, KEY=VALUE (repeatable), e.g. blade.gap_over_D=2.0");
  cmd->add_option("--threads", args->threads, "OpenMP threads (default: run.threads, 0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", args->resume, "continue from DIR/checkpoint.bin to the same final state");
  cmd->add_flag("--quiet", args->quiet, "no progress output");
  cmd->add_option("--stop-after-steps", args->stop_after, "testing: checkpoint and stop after N steps, as on SIGTERM")
      ->group("");
  cmd->callback([args]() {
    scene::Scene sc = scene::Scene::load(args->scene);
    for (const auto& s : args->sets) sc.set(s);
    record::RunOptions o;
    o.out_dir = args->out.empty() ? "runs/" + std::filesystem::path(args->scene).stem().string() : args->out;
    o.threads = args->threads;
    o.resume = args->resume;
    o.progress = !args->quiet;
    o.stop_after_steps = args->stop_after;
    const record::RunResult r = record::run_spreading(sc, o);
    if (r.interrupted) {
      if (r.summary.contains("state_hash"))
        std::fprintf(stderr, "run interrupted; state hash %s\n", r.summary["state_hash"].get<std::string>().c_str());
      else
        std::fprintf(stderr, "run interrupted while pouring the bed\n");
      throw CLI::RuntimeError(3);
    }
    const auto& s = r.summary;
    std::printf("run finished: %s\n  clumps %lld, spheres %lld, steps %lld, dt %.3g s, wall %.1f s, %.3g sphere-steps/s\n"
                "  layer mass %.4g kg (flow %.4g kg), state hash %s\n",
                o.out_dir.c_str(), s["clumps"].get<long long>(), s["spheres"].get<long long>(),
                s["steps"].get<long long>(), s["dt"].get<double>(), s["wall_seconds"].get<double>(),
                s["sphere_steps_per_second"].get<double>(), s["layer_mass"].get<double>(),
                s["flow_mass"].get<double>(), s["state_hash"].get<std::string>().c_str());
  });
}

const CommandRegistrar reg("run", &add_run);

}  // namespace
}  // namespace spreadlab::app
