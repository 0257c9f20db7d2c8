// `spreadlab shapes generate --seed S --out DIR`: regenerates the multi-sphere shape templates
// of the powder (engine/scene/powder.h) and writes DIR/shapes.json and DIR/README.md.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "app/commands.h"
#include "engine/scene/powder.h"
#include "engine/util/atomic_file.h"

namespace {

using namespace spreadlab::powder;

struct Stats {
  double mean_ar = 0, mean_q = 0, min_r_um = 1e300;
  int spheres_min = 1 << 30, spheres_max = 0;
};

Stats class_stats(const ShapeSet& s, int c) {
  Stats st;
  for (const auto& t : s.classes[c]) {
    st.mean_ar += t.aspect_ratio / s.classes[c].size();
    st.mean_q += t.dv_over_da / s.classes[c].size();
    st.min_r_um = std::min(st.min_r_um, t.min_radius * s.class_edges[c] * 1e6);
    st.spheres_min = std::min(st.spheres_min, static_cast<int>(t.spheres.size()));
    st.spheres_max = std::max(st.spheres_max, static_cast<int>(t.spheres.size()));
  }
  return st;
}

// (sum d_v^3 / N)^(1/3) and (sum d_a^3 / N)^(1/3) of a sampled paper powder, um.
void population_means(const ShapeSet& s, double& dv, double& da) {
  const auto pop = sample_powder(200000, Psd::paper(), s, 1);
  double v3 = 0, a3 = 0;
  for (const auto& p : pop) {
    const double d = s.classes[p.cls][p.shape].dv_over_da * p.d_a;
    v3 += d * d * d;
    a3 += p.d_a * p.d_a * p.d_a;
  }
  dv = std::cbrt(v3 / pop.size()) * 1e6;
  da = std::cbrt(a3 / pop.size()) * 1e6;
}

std::string readme(const ShapeSet& s) {
  std::ostringstream o;
  char line[256];
  o << "# Powder shape templates\n\n"
       "`shapes.json` holds the multi-sphere templates of the four size classes of the paper's "
       "gas-atomised 316L powder (physics.md section 1). It is generated; do not edit it by hand. "
       "Regenerate with\n\n    " << s.generated_by << "\n\n"
       "(this also rewrites this README). The generator is `engine/scene/powder_shapes.cpp`, the "
       "API `engine/scene/powder.h`; `load_shapes` checks the file.\n\n"
       "Each template is stored at rest (pose of lowest centre of mass on a plane, z up, centre of "
       "mass at the origin) and scaled so that its projected-area diameter at rest d_a is 1: "
       "sphere `[x, y, z, r]` are in units of the particle's d_a. Spheres are never smaller than "
       "5 um in radius at the smallest size of their class (the time step scales with the smallest "
       "radius).\n\n"
       "| class | d_a (um) | templates | spheres | mean aspect ratio | mean d_v/d_a | smallest radius at the class's smallest d_a (um) |\n"
       "|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < static_cast<int>(s.classes.size()); ++c) {
    const Stats st = class_stats(s, c);
    std::snprintf(line, sizeof line, "| %d | %g-%g | %zu | %d-%d | %.3f | %.3f | %.2f |\n", c,
                  s.class_edges[c] * 1e6, s.class_edges[c + 1] * 1e6, s.classes[c].size(),
                  st.spheres_min, st.spheres_max, st.mean_ar, st.mean_q, st.min_r_um);
    o << line;
  }
  double dv = 0, da = 0;
  population_means(s, dv, da);
  std::snprintf(line, sizeof line,
                "\nWith the paper's size distribution (200,000 sampled clumps): (sum d_a^3 / N)^(1/3) = "
                "%.2f um, volume-equivalent (sum d_v^3 / N)^(1/3) = %.2f um (paper: 33.4 um).\n",
                da, dv);
  o << line;
  return o.str();
}

void add_shapes_command(CLI::App& app) {
  CLI::App* c = app.add_subcommand("shapes", "Powder shape templates");
  c->require_subcommand(1);
  auto seed = std::make_shared<uint64_t>(2018);
  auto out = std::make_shared<std::string>("assets/shapes");
  CLI::App* g = c->add_subcommand("generate", "Regenerate the multi-sphere templates (shapes.json, README.md)");
  g->add_option("--seed", *seed, "random seed of the generator")->capture_default_str();
  g->add_option("--out", *out, "output folder")->capture_default_str();
  g->callback([seed, out] {
    const ShapeSet s = generate_shapes(*seed);
    spreadlab::make_dirs(*out);
    spreadlab::write_file_atomic(*out + "/shapes.json", shapes_json(s));
    spreadlab::write_file_atomic(*out + "/README.md", readme(s));
    for (int k = 0; k < static_cast<int>(s.classes.size()); ++k) {
      const Stats st = class_stats(s, k);
      std::printf("class %d (%g-%g um): %zu templates, %d-%d spheres, aspect ratio %.3f, d_v/d_a %.3f, "
                  "smallest sphere %.2f um\n",
                  k, s.class_edges[k] * 1e6, s.class_edges[k + 1] * 1e6, s.classes[k].size(),
                  st.spheres_min, st.spheres_max, st.mean_ar, st.mean_q, st.min_r_um);
    }
    std::printf("shapes: seed %llu -> %s/shapes.json\n", static_cast<unsigned long long>(*seed), out->c_str());
  });
}

const spreadlab::app::CommandRegistrar reg("shapes", &add_shapes_command);

}  // namespace
