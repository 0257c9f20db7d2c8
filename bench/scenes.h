// Standard benchmark scenes (docs/performance.md), built in code and settled once, then cached
// on disk so that reruns start at once:
//   spheres-<N>k   N thousand spheres, d uniform in 20-45 um (quantised to 0.25 um), a settled
//                  bed about 10 D deep on a flat floor, end walls in x, periodic y (W = 450 um)
//   clumps-3       1,700 straight 3-sphere clumps (radius 10 or 14 um, centres r apart)
//   clumps-paper-lite  2,000 clumps sampled from the paper's powder (assets/shapes/shapes.json)
// Material and law (performance.md's reference): E = 2.1 GPa, nu = 0.3, rho = 7980 kg/m^3,
// e = 0.64, mu = 0.5, gamma = 1.4 mJ/m^2, jkr + viscoelastic_e + mindlin, no rolling,
// dt = 1e-8 s, gravity -z. The same systems are written as LAMMPS/LIGGGHTS data files for the
// peer decks in bench/peers/.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/core/world.h"

namespace spreadlab::bench {

struct BenchWorld {
  std::unique_ptr<World> world;
  std::string name;
  bool from_cache = false;
  std::string cache_path;
  double settle_wall_seconds = 0;
};

std::vector<std::string> scene_names();  // the standard names (spheres-<N>k takes any N)

// The scene's model at full stiffness (the benchmark's physics), no clumps.
Model bench_model(const std::string& name);

// The settled scene, from cache_dir when it holds it (cache_dir "" = no cache). Throws
// InputError for an unknown name. `log` (may be null) receives progress lines.
BenchWorld make_bench_world(const std::string& name, const std::string& cache_dir,
                            void (*log)(const char*) = nullptr);

// Default cache folder: $SPREADLAB_BENCH_CACHE, else $XDG_CACHE_HOME/spreadlab/bench, else
// ~/.cache/spreadlab/bench.
std::string default_cache_dir();

// Bytes per sphere of the State's arrays (capacities) and the clump types, by group.
struct MemoryBreakdown {
  double clumps = 0;         // per-clump arrays (pose, velocities, forces)
  double spheres = 0;        // per-sphere arrays incl. the list's row starts and reference positions
  double wall_contacts = 0;  // wall-contact keys, histories and rolling springs
  double pair_list = 0;      // per-entry arrays of the neighbour list (partner, history, forces)
  double types = 0;          // Model::types (shape templates)
  double total() const { return clumps + spheres + wall_contacts + pair_list + types; }
};
MemoryBreakdown memory_breakdown(const World& w);
// Their sum: bytes of State (array capacities incl. the neighbour list and contact history)
// plus the Model's clump types, per sphere.
double bytes_per_sphere(const World& w);

// Writes the system as a LAMMPS data file (atom_style sphere, or hybrid sphere molecular for
// clumps: one molecule per clump) for the peer decks. Lengths in m, SI units.
std::string lammps_data(const World& w, bool molecular);

}  // namespace spreadlab::bench
