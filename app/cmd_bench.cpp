// spreadlab bench [--scene NAME] [--threads N] [--steps S] [--order morton|settled] [--contact-lanes 0|4|8] [--json] [--cache-dir DIR]
// Runs a standard benchmark scene (bench/scenes.h) from its cached settled bed and prints the
// figures of docs/performance.md: sphere-steps/s, clump-steps/s, contacts per sphere, bytes
// per sphere. Only the stepping phase is timed.
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "bench/scenes.h"
#include "engine/core/forces.h"
#include "engine/core/hash.h"
#include "engine/core/spatial_order.h"
#include "engine/util/atomic_file.h"

namespace spreadlab::app {
namespace {

struct BenchArgs {
  std::string scene = "spheres-20k";
  int threads = 0;
  long long steps = 0;
  long long warmup = 200;
  bool json = false;
  std::string cache_dir;
  bool no_cache = false;
  std::string export_lammps;
  std::string order = "settled";
  int contact_lanes = 8;
};

void log_stderr(const char* s) { std::fprintf(stderr, "%s\n", s); }

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void add_bench(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "performance benchmark on a standard scene (docs/performance.md)");
  cmd->add_option("--scene", a->scene, "spheres-<N>k (e.g. spheres-20k), clumps-3, clumps-paper-lite")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "OpenMP threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--steps", a->steps, "timed steps (default: about 4e7 sphere-steps, at least 200)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--warmup", a->warmup, "untimed steps before timing")->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->add_option("--cache-dir", a->cache_dir, "settled-bed cache (default ~/.cache/spreadlab/bench)");
  cmd->add_flag("--no-cache", a->no_cache, "settle again, do not read or write the cache");
  cmd->add_option("--order", a->order,
                  "memory order of the clumps while stepping: settled (the bed's own, lattice-by-layers order, as "
                  "spreadlab runs by default) or morton (a space-filling curve: run.spatial_order = true)")
      ->capture_default_str()
      ->check(CLI::IsMember({"morton", "settled"}));
  cmd->add_option("--contact-lanes", a->contact_lanes,
                  "the widest lanes of the sphere-sphere contacts: 8 (AVX-512 where the CPU has it, else AVX2), 4 "
                  "(AVX2), 0 (one at a time); the same bits at every width")
      ->capture_default_str()
      ->check(CLI::IsMember({0, 4, 8}));
  cmd->add_option("--export-lammps", a->export_lammps,
                  "write the settled system as a LAMMPS/LIGGGHTS data file (bench/peers) and stop");
  cmd->callback([a]() {
    if (a->threads > 0) omp_set_num_threads(a->threads);
    const std::string dir = a->no_cache ? "" : (a->cache_dir.empty() ? bench::default_cache_dir() : a->cache_dir);
    bench::BenchWorld bw = bench::make_bench_world(a->scene, dir, a->json ? nullptr : &log_stderr);
    World& w = *bw.world;
    const State& s = w.state();
    const double ns = static_cast<double>(s.n_spheres()), nc = static_cast<double>(s.n_clumps());
    if (!a->export_lammps.empty()) {
      write_file_atomic(a->export_lammps, bench::lammps_data(w, s.n_spheres() != s.n_clumps()));
      std::printf("wrote %s (%zu spheres, %zu clumps)\n", a->export_lammps.c_str(), s.n_spheres(), s.n_clumps());
      return;
    }
    // after the export: the peers read the settled order (their own sorting is theirs)
    if (a->order == "morton") sort_clumps_spatially(w.model(), w.state());
    w.set_contact_lane_width(a->contact_lanes);
    const long long steps = a->steps > 0 ? a->steps : std::max<long long>(200, static_cast<long long>(4e7 / ns));
    w.run(a->warmup);
    const int64_t builds0 = s.nb.builds, close_builds0 = w.close_list().builds;
    size_t touching = 0, entries = 0, close_entries = 0, samples = 0;
    const double cpu0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    const long long sample_every = std::max<long long>(1, steps / 20);
    for (long long k = 0; k < steps; ++k) {
      w.step();
      if (k % sample_every == 0) {  // outside the engine, cheap, a few times per run
        for (uint8_t t : s.nb.touching) touching += t;
        entries += s.nb.size();
        if (w.close_list().valid) close_entries += w.close_list().k.size();
        ++samples;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    // the sampling loop is timed too; it is < 0.1 % of a step
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    const double contacts = 2.0 * static_cast<double>(touching) / static_cast<double>(samples) / ns;
    nlohmann::json j;
    j["scene"] = a->scene;
    j["threads"] = omp_get_max_threads();
    j["spheres"] = s.n_spheres();
    j["clumps"] = s.n_clumps();
    j["steps"] = steps;
    j["dt"] = w.model().stepping.dt;
    j["wall_seconds"] = wall;
    j["sphere_steps_per_second"] = ns * static_cast<double>(steps) / wall;
    j["clump_steps_per_second"] = nc * static_cast<double>(steps) / wall;
    j["ns_per_sphere_step"] = 1e9 * wall / (ns * static_cast<double>(steps));
    // CPU time of the process (all threads): on a shared, loaded machine the wall time
    // measures the machine's load; cpu_seconds / threads is what the run would take alone
    j["cpu_seconds"] = cpu;
    j["sphere_steps_per_cpu_second"] = ns * static_cast<double>(steps) / cpu;
    j["contacts_per_sphere"] = contacts;
    j["list_entries_per_sphere"] = static_cast<double>(entries) / static_cast<double>(samples) / ns;
    j["neighbour_builds"] = s.nb.builds - builds0;
    j["close_entries_per_sphere"] = static_cast<double>(close_entries) / static_cast<double>(samples) / ns;
    j["close_builds"] = w.close_list().builds - close_builds0;
    j["close_skin_over_skin"] = w.close_list().skin / w.model().stepping.skin;  // the last build's (adapted)
    j["bytes_per_sphere"] = bench::bytes_per_sphere(w);
    {
      const bench::MemoryBreakdown mb = bench::memory_breakdown(w);
      j["bytes_per_sphere_by_group"] = {{"clumps", mb.clumps}, {"spheres", mb.spheres},
                                        {"wall_contacts", mb.wall_contacts}, {"pair_list", mb.pair_list},
                                        {"types", mb.types}};
    }
    j["peak_rss_bytes_per_sphere"] = static_cast<double>(ru.ru_maxrss) * 1024.0 / ns;
    j["from_cache"] = bw.from_cache;
    j["settle_wall_seconds"] = bw.settle_wall_seconds;
    j["law"] = w.model().law.description;
    j["order"] = a->order;
    j["contact_lanes"] = contact_lanes(w.model(), s);  // 8: AVX-512, 4: AVX2, 0: none (the same bits)
    j["state_hash"] = hash_hex(state_hash(s));
    if (a->json) {
      std::printf("%s\n", j.dump().c_str());
      return;
    }
    std::printf("bench %s: %zu spheres in %zu clumps, %d thread(s), %lld steps of %.3g s%s\n",
                a->scene.c_str(), s.n_spheres(), s.n_clumps(), omp_get_max_threads(), steps,
                w.model().stepping.dt, bw.from_cache ? " (settled bed from cache)" : "");
    std::printf("  %.4g sphere-steps/s, %.4g clump-steps/s, %.1f ns per sphere-step (wall %.2f s)\n",
                j["sphere_steps_per_second"].get<double>(), j["clump_steps_per_second"].get<double>(),
                j["ns_per_sphere_step"].get<double>(), wall);
    std::printf("  CPU %.2f s: %.4g sphere-steps per CPU second (the machine's load does not count)\n", cpu,
                j["sphere_steps_per_cpu_second"].get<double>());
    std::printf("  %.2f contacts per sphere, %.2f list entries per sphere, %lld rebuilds\n", contacts,
                j["list_entries_per_sphere"].get<double>(), static_cast<long long>(s.nb.builds - builds0));
    std::printf("  %.2f close entries per sphere (the ones the rows test), %lld close-list builds\n",
                j["close_entries_per_sphere"].get<double>(), static_cast<long long>(w.close_list().builds - close_builds0));
    std::printf("  %.0f bytes per sphere (state + lists + history), peak RSS %.0f bytes per sphere\n",
                j["bytes_per_sphere"].get<double>(), j["peak_rss_bytes_per_sphere"].get<double>());
    const int lanes = j["contact_lanes"].get<int>();
    std::printf("  sphere-sphere contacts %s\n", lanes == 8   ? "eight at a time in AVX-512 lanes"
                                                 : lanes == 4 ? "four at a time in AVX2 lanes"
                                                              : "one at a time");
  });
}

const CommandRegistrar reg("bench", &add_bench);

}  // namespace
}  // namespace spreadlab::app
