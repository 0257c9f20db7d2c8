// `spreadlab patches LAYER.csv --gap-over-D G [options] --out DIR`: analyses A4, A5, A9 of any
// layer file; writes DIR/patches.json, patches.csv, patch_lengths.csv and patch_map.png.
#include <cstdio>
#include <optional>
#include <string>

#include "app/commands.h"
#include "engine/analysis/layer_csv.h"
#include "engine/analysis/outputs.h"
#include "engine/analysis/patch_map.h"
#include "engine/analysis/patches.h"

namespace {

struct PatchesOptions {
  std::string layer, out;
  double gap = 0, D = 45e-6, width = 10, crit = 1.0;
  std::optional<double> x_from, x_to, spread_time;
};

void add_patches_command(CLI::App& app) {
  auto o = std::make_shared<PatchesOptions>();
  CLI::App* c = app.add_subcommand("patches", "Empty patches (A4, A5) and layer quality (A9) of a layer file");
  c->add_option("LAYER", o->layer, "layer.csv: x,y,z,volume[,id,class,d_v] (SI units)")->required();
  c->add_option("--gap-over-D", o->gap, "blade gap delta / D (must exceed the critical gap)")->required();
  c->add_option("--D", o->D, "clump diameter scale D (m)")->capture_default_str();
  c->add_option("--width-over-D", o->width, "periodic width across y, over D")->capture_default_str();
  c->add_option("--critical-gap-over-D", o->crit, "critical gap delta_c / D in Eq. 5")->capture_default_str();
  c->add_option("--x-from-over-D", o->x_from, "window start x / D (default: the smallest clump x)");
  c->add_option("--x-to-over-D", o->x_to, "window end x / D (default: the largest clump x)");
  c->add_option("--spread-time", o->spread_time, "spreading time of the window, s (default: window length / 0.08 m/s)");
  c->add_option("--out", o->out, "output folder")->required();
  c->callback([o] {
    using namespace spreadlab::analysis;
    Layer layer = read_layer_csv(o->layer);
    PatchParams p;
    p.D = o->D;
    p.gap_over_D = o->gap;
    p.width_over_D = o->width;
    p.critical_gap_over_D = o->crit;
    p.x_from_over_D = o->x_from;
    p.x_to_over_D = o->x_to;
    p.spread_time_s = o->spread_time;
    PatchResult r = analyse_patches(layer, p);
    OutputSet out;
    out.add("patches.json", patches_json(r).dump(2) + "\n");
    out.add("patches.csv", patches_csv(r));
    out.add("patch_lengths.csv", patch_lengths_csv(r));
    out.add("patch_map.png", patch_map_png(layer, r));
    out.write(o->out);
    std::printf("patches: %zu patches (longest %g D, mean %g D), coverage %.4f, solid fraction %.4f -> %s\n",
                r.patches.size(), r.longest_over_D, r.mean_length_over_D, r.coverage, r.solid_fraction_mean,
                o->out.c_str());
  });
}

const spreadlab::app::CommandRegistrar reg("patches", &add_patches_command);

}  // namespace
