// `spreadlab jams FLOW.csv --t0 SECONDS [options] --out DIR`: analysis A6 of any flow file;
// writes DIR/jams.json, jams.csv, jam_histogram.csv and jams.png (Fig. 16 with the exponential
// fit and the Poisson baseline).
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "engine/analysis/figures.h"
#include "engine/analysis/flow_csv.h"
#include "engine/analysis/jams.h"
#include "engine/analysis/outputs.h"
#include "engine/analysis/plots.h"

namespace {

struct JamsOptions {
  std::string flow, out;
  spreadlab::analysis::JamParams p;
  double gap = 0;
};

void add_jams_command(CLI::App& app) {
  auto o = std::make_shared<JamsOptions>();
  CLI::App* c = app.add_subcommand("jams", "Jamming events (A6) from a mass-flow file");
  c->add_option("FLOW", o->flow, "flow.csv: t_start,t_end,mass[,count] (s, s, kg)")->required();
  c->add_option("--t0", o->p.t0, "time scale t0 = D / U (s)")->required();
  c->add_option("--window-over-t0", o->p.window_over_t0,
                "sampling window / t0 (a multiple of the file's window)")->capture_default_str();
  c->add_option("--long-jam-over-t0", o->p.long_jam_over_t0, "shortest 'long' jam / t0")->capture_default_str();
  c->add_option("--bin-over-t0", o->p.bin_over_t0, "duration bin width of the histogram / t0")->capture_default_str();
  c->add_option("--gap-over-D", o->gap, "gap, only for the plot legend");
  c->add_option("--out", o->out, "output folder")->required();
  c->callback([o] {
    using namespace spreadlab::analysis;
    FlowSeries f = read_flow_csv(o->flow);
    JamResult r = analyse_jams(f, o->p);
    OutputSet out;
    out.add("jams.json", jams_json(r).dump(2) + "\n");
    out.add("jams.csv", jams_csv(r));
    out.add("jam_histogram.csv", jam_histogram_csv(r));
    PlotSpec spec = fig16_jams({jam_curve(o->gap, r)}, true);
    if (o->gap == 0) {
      const std::string pre = gap_label(0) + " ";  // no gap given: no gap in the legend
      for (auto& s : spec.series)
        if (s.title.rfind(pre, 0) == 0) s.title.erase(0, pre.size());
      for (auto& fn : spec.functions)
        if (fn.title.rfind(pre, 0) == 0) fn.title.erase(0, pre.size());
    }
    std::string err;
    if (auto png = render_plot(spec, &err)) out.add("jams.png", *png);
    else std::fprintf(stderr, "spreadlab: warning: jams.png not drawn: %s\n", err.c_str());
    out.write(o->out);
    std::printf("jams: %zu jams (+%zu censored at the series ends), longest %.4g t0, %d long (>= %g t0); "
                "Poisson baseline expects %.3g jams -> %s\n",
                r.jams.size(), r.censored.size(), r.max_duration_over_t0, r.n_long, o->p.long_jam_over_t0,
                r.baseline_total, o->out.c_str());
  });
}

const spreadlab::app::CommandRegistrar reg("jams", &add_jams_command);

}  // namespace
