// spreadlab gap ...: the sim-to-real diagnosis (gap-diagnosis.md).
//   gap effects                          the candidate effects (name, keys, off, range)
//   gap observe RUNDIR... --out OBS.json observations (mean and spread over seeds) from runs
//   gap diagnose --real OBS.json --scene SCENE.toml [--effects a,b] [--fidelity fast|paper]
//                [--withhold KEY=VALUES] [--replicates R] [--jobs N] --out DIR
//   gap selftest [--trials N] [--seed S] [--fidelity fast] [--scene SCENE] --out DIR
//   gap power [--effects a,b] [--strength NAME=S1,S2]... [--seeds N] [--fidelity fast] --out DIR
// Simulations are child processes of this executable (or, with --scheduler slurm, the tasks of
// a Slurm job array per batch, scripts in CACHE/slurm/), cached by scene hash in --cache
// (default $SPREADLAB_CACHE/gap or ~/.cache/spreadlab/gap), so a re-run is free.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.h"
#include "app/scheduler_cli.h"
#include "engine/gap/diagnose.h"
#include "engine/gap/effects.h"
#include "engine/gap/observations.h"
#include "engine/gap/power.h"
#include "engine/gap/selftest.h"
#include "engine/gap/simulator.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::app {
namespace {

namespace fs = std::filesystem;

std::string default_cache() {
  if (const char* c = std::getenv("SPREADLAB_CACHE"); c && *c) return std::string(c) + "/gap";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/spreadlab/gap";
  return ".spreadlab-cache/gap";
}

struct SimArgs {
  std::string scene, fidelity = "fast", effects, cache, engine;
  std::vector<std::string> sets;
  int replicates = gap::DiagnoseOptions{}.replicates, baseline_replicates = 3, grid = 2, jobs = 0, threads = 1;
  double huber_k = gap::DiagnoseOptions{}.huber_k;
  double tie_delta_chi2 = gap::DiagnoseOptions{}.tie_delta_chi2;
  double tie_sigmas = gap::DiagnoseOptions{}.tie_sigmas;
  std::string confirm_rule = gap::DiagnoseOptions{}.confirm_rule;
  int confirm_candidates = gap::DiagnoseOptions{}.confirm_candidates;
  std::string noise_from = "all";
  std::string noise_pool = "10";  // DiagnoseOptions::noise_pool_dof, or "pooled"
  std::string real_floor = gap::DiagnoseOptions{}.real_sampling_floor ? "model" : "none";
  std::string likelihood = gap::DiagnoseOptions{}.student_t ? "student-t" : "normal";
  long long seed = 1;
  batch::SchedulerArgs sched;
};

// diagnosis: also the options of the diagnosis itself (grid, ranking, confirmation, noise model)
void add_sim_options(CLI::App* c, SimArgs& a, bool scene_required, bool seed_option = true, bool diagnosis = true) {
  auto* o = c->add_option("--scene", a.scene, "the model: a scene file (TOML)");
  if (scene_required) o->required();
  c->add_option("--set", a.sets, "override a scene key of the model, KEY=VALUE (repeatable)");
  c->add_option("--effects", a.effects, "candidate effects, comma separated (default: all; see `gap effects`)");
  c->add_option("--fidelity", a.fidelity, "fast (a tiny domain: 150 clumps, 5 D wide, 10 D layer) | paper (the scene as given)");
  if (diagnosis) {
    c->add_option("--replicates", a.replicates, "seeds per effect strength, per confirmation and per shrink point (default 5)")
        ->check(CLI::Range(1, 100));
    c->add_option("--baseline-replicates", a.baseline_replicates, "seeds of the baseline, for the noise (default 3)")
        ->check(CLI::Range(2, 100));
    c->add_option("--grid", a.grid, "strengths simulated per effect besides the baseline's (default 2)")
        ->check(CLI::Range(1, 20));
    c->add_option("--huber-k", a.huber_k,
                  "rank effects by Huber's misfit with this k instead of chi^2 (default 0: plain chi^2)")
        ->check(CLI::Range(0.0, 100.0));
    c->add_option("--tie-delta-chi2", a.tie_delta_chi2,
                  "report candidates whose fit is within this chi^2 of the blamed effect's as not distinguished "
                  "(default 2; 0: only alike signatures)")
        ->check(CLI::Range(0.0, 1000.0));
    c->add_option("--tie-sigmas", a.tie_sigmas,
                  "also report candidates within this many standard deviations of the chi^2 difference's own noise "
                  "(the responses are few-seed means) as not distinguished (default 1; 0: the fixed delta alone)")
        ->check(CLI::Range(0.0, 100.0));
    c->add_option("--confirm", a.confirm_rule,
                  "best: re-simulate the leading candidates and blame the lowest re-simulated misfit (default); "
                  "first: blame the first confirmed candidate in BIC order")
        ->check(CLI::IsMember({"best", "first"}));
    c->add_option("--confirm-candidates", a.confirm_candidates,
                  "the leading candidates re-simulated at most (default " +
                      std::to_string(gap::DiagnoseOptions{}.confirm_candidates) + "; 0: blame the best fit unconfirmed)")
        ->check(CLI::Range(0, 20));
    c->add_option("--noise-from", a.noise_from,
                  "all: the simulation noise from every replicated simulation, baseline and response grid (default); "
                  "baseline: from the baseline's seeds alone")
        ->check(CLI::IsMember({"all", "baseline"}));
    c->add_option("--noise-pool", a.noise_pool,
                  "each condition's simulation variance shrunk toward its pool over the conditions, the pool worth "
                  "this many degrees of freedom (default 10; 0: each condition's own; pooled: the pool alone)")
        ->check([](const std::string& v) -> std::string {
          if (v == "pooled") return "";
          char* end = nullptr;
          const double k = std::strtod(v.c_str(), &end);
          return end != v.c_str() && *end == '\0' && k >= 0 && std::isfinite(k)
                     ? ""
                     : "'" + v + "' is neither 'pooled' nor a number of degrees of freedom >= 0";
        });
    c->add_option("--real-floor", a.real_floor,
                  "none: the data's sigma as given (default); model: an observation's sigma is at least the model's "
                  "seed scatter over sqrt(its repeats n)")
        ->check(CLI::IsMember({"model", "none"}));
    c->add_option("--likelihood", a.likelihood,
                  "normal: rank effects by chi^2 (default); student-t: by Student's t misfit, each point's degrees "
                  "of freedom from its real sigma's (the observations' sigma_dof) and its simulated sigma's, so a "
                  "sigma from few repeats counts as the estimate it is")
        ->check(CLI::IsMember({"normal", "student-t"}));
  }
  c->add_option("--jobs", a.jobs, "simulations at a time (default: all cores)")->check(CLI::NonNegativeNumber);
  c->add_option("--threads-per-run", a.threads, "threads of each simulation (default 1)")->check(CLI::PositiveNumber);
  c->add_option("--engine", a.engine, "the spreadlab executable the simulations run with (default: this one)");
  c->add_option("--cache", a.cache, "simulation cache folder (default $SPREADLAB_CACHE/gap or ~/.cache/spreadlab/gap)");
  if (seed_option) c->add_option("--seed", a.seed, "first replicate seed of the model runs (default 1)");
  add_scheduler_options(c, a.sched);
}

scene::Scene model_scene(const SimArgs& a) {
  scene::Scene s = a.scene.empty() ? scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml") : scene::Scene::load(a.scene);
  for (const auto& x : a.sets) s.set(x);
  gap::apply_fidelity(s, a.fidelity);
  return s;
}

// --observables of selftest and power: none given = the tier's rig, "all" = every observable
// (an empty list), else the names (selftest and power_study check them).
std::vector<std::string> rig_observables(const std::vector<std::string>& given, const std::string& fidelity) {
  if (given.empty()) return gap::default_selftest_observables(fidelity);
  if (given.size() == 1 && given[0] == "all") return {};
  return given;
}

gap::DiagnoseOptions diag_options(const SimArgs& a) {
  gap::DiagnoseOptions d;
  d.effects = gap::parse_effect_list(a.effects);
  d.replicates = a.replicates;
  d.baseline_replicates = a.baseline_replicates;
  d.grid_points = a.grid;
  d.huber_k = a.huber_k;
  d.tie_delta_chi2 = a.tie_delta_chi2;
  d.tie_sigmas = a.tie_sigmas;
  d.confirm_rule = a.confirm_rule;
  d.confirm_candidates = a.confirm_candidates;
  d.noise_from_responses = a.noise_from == "all";
  d.noise_pool_dof = a.noise_pool == "pooled" ? HUGE_VAL : std::strtod(a.noise_pool.c_str(), nullptr);
  d.real_sampling_floor = a.real_floor == "model";
  d.student_t = a.likelihood == "student-t";
  if (d.student_t && d.huber_k > 0) {
    std::ostringstream k;
    k << a.huber_k;
    throw InputError("--likelihood student-t and --huber-k " + k.str() + ": two robust misfits at once; choose one");
  }
  d.seed = a.seed;
  return d;
}

std::unique_ptr<gap::EngineSimulator> make_sim(const SimArgs& a) {
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  const std::string cache = a.cache.empty() ? default_cache() : a.cache;
  std::error_code ec;
  const std::string engine = a.engine.empty() ? gap::self_exe() : fs::absolute(a.engine, ec).string();
  std::shared_ptr<batch::Scheduler> sched = batch::make_scheduler(a.sched, jobs, cache + "/slurm", a.threads, "spreadlab-gap");
  return std::make_unique<gap::EngineSimulator>(engine, cache, jobs, a.threads, true, sched);
}

void add_gap(CLI::App& app) {
  CLI::App* gapc = app.add_subcommand("gap", "sim-to-real gap diagnosis: observe, diagnose, selftest, power, effects");
  gapc->require_subcommand(1);

  CLI::App* eff = gapc->add_subcommand("effects", "list the candidate effects (name, scene keys, off value, range)");
  eff->callback([] {
    for (const auto& e : gap::effects()) {
      std::string keys;
      for (const auto& k : e.keys) keys += (keys.empty() ? "" : ",") + k;
      std::printf("%-20s %-28s off %-8g range [%g, %g]%s%s%s  %s\n", e.name.c_str(), keys.c_str(), e.off, e.lo, e.hi,
                  e.log_scale ? " log" : "", e.discrete ? " discrete" : "",
                  e.default_candidate ? "" : " (not a default candidate: --effects NAME or all)", e.strength_doc.c_str());
    }
  });

  struct ObserveArgs {
    std::vector<std::string> dirs;
    std::string out;
    bool pool = false;
  };
  auto ob = std::make_shared<ObserveArgs>();
  CLI::App* obs = gapc->add_subcommand("observe", "observations (mean and spread over seeds, grouped by gap and speed) from run directories");
  obs->add_option("RUNDIR", ob->dirs, "run directories (their analyses are run first when missing)")->required();
  obs->add_option("--out", ob->out, "observations file to write (JSON)")->required();
  obs->add_flag("--pool-spread", ob->pool,
                "one spread per observable (and profile point, speed), pooled over the conditions (few seeds each)");
  obs->callback([ob] {
    std::vector<gap::RunObservables> runs;
    for (const auto& d : ob->dirs) runs.push_back(gap::observe_run_dir(d));
    gap::Observations o = gap::combine_runs(runs, 0.02, ob->pool);
    o.description = "spreadlab gap observe of " + std::to_string(runs.size()) + " runs";
    gap::write_observations(ob->out, o);
    std::printf("gap observe: %zu observations from %zu runs -> %s\n", o.items.size(), runs.size(), ob->out.c_str());
  });

  auto da = std::make_shared<SimArgs>();
  auto dreal = std::make_shared<std::string>();
  auto dout = std::make_shared<std::string>();
  auto dwith = std::make_shared<std::string>();
  auto dnoresim = std::make_shared<bool>(false);
  CLI::App* dg = gapc->add_subcommand("diagnose", "where the gap lies, which effect causes it, how far it shrinks");
  dg->add_option("--real", *dreal, "observations file (JSON, gap-diagnosis.md)")->required();
  add_sim_options(dg, *da, true);
  dg->add_option("--withhold", *dwith,
                 "data kept out of the fit: gap_over_D=V,... | speed=V,... | observable=NAME,... | none "
                 "(default: the largest gap; with one condition, every other observable)");
  dg->add_flag("--no-resimulate", *dnoresim, "shrink from the interpolated response instead of a new simulation");
  dg->add_option("--out", *dout, "output folder (gap_report.json, report.md, gap_map.png, attribution.png)")->required();
  dg->callback([da, dreal, dout, dwith, dnoresim] {
    const gap::Observations real = gap::read_observations(*dreal);
    const scene::Scene s = model_scene(*da);
    gap::DiagnoseOptions d = diag_options(*da);
    d.withhold = *dwith;
    d.resimulate_shrink = !*dnoresim;
    auto sim = make_sim(*da);
    gap::Diagnosis r;
    try {
      r = gap::diagnose(real, s, d, *sim);
    } catch (const InputError& e) {
      // diagnose names the entry (observations[i]); the file is ours to name
      const std::string m = e.what();
      throw InputError(m.rfind("observations[", 0) == 0 ? *dreal + ": " + m : m);
    }
    r.files.write(*dout);
    std::printf("gap diagnose: best effect %s", r.best_effect.c_str());
    if (r.best_effect != "none") std::printf(" (strength %.4g)", r.best_strength);
    const auto& sh = r.report["shrink"];
    if (sh.contains("calibration"))
      std::printf("; calibration chi2 %.4g -> %.4g", sh["calibration"]["chi2_before"].get<double>(),
                  sh["calibration"]["chi2_after"].get<double>());
    if (sh.contains("withheld") && sh["withheld"].is_object())
      std::printf("; withheld chi2 %.4g -> %.4g", sh["withheld"]["chi2_before"].get<double>(),
                  sh["withheld"]["chi2_after"].get<double>());
    std::printf("; %d simulations run -> %s\n", sim->runs_done(), dout->c_str());
  });

  auto sa = std::make_shared<SimArgs>();
  auto so = std::make_shared<gap::SelftestOptions>();
  auto sout = std::make_shared<std::string>();
  auto shidden = std::make_shared<std::string>();
  auto sgaps = std::make_shared<std::vector<double>>(std::vector<double>{1.5, 2.5, 2.0});
  auto sseed = std::make_shared<unsigned long long>(1);
  CLI::App* st = gapc->add_subcommand("selftest", "blind check: a hidden effect and strength, synthetic data, the diagnosis not told");
  st->add_option("--trials", so->trials, "trials (default 2)")->check(CLI::Range(1, 1000));
  st->add_option("--seed", *sseed, "seed of the hidden draws and the noise (default 1)");
  add_sim_options(st, *sa, false, false);
  st->add_option("--hidden", *shidden, "effects that may be hidden (default: the candidates)");
  st->add_option("--gaps", *sgaps, "gaps of the synthetic data; the last is withheld (default 1.5 2.5 2.0)");
  st->add_option("--noise", so->noise_rel, "relative measurement noise (default 0.03)");
  auto sobs = std::make_shared<std::vector<std::string>>();
  st->add_option("--observables", *sobs,
                 "observables the synthetic data hold, as a rig that measures only some; 'all': every one (default at "
                 "--fidelity fast: all but heap_angle_deg and ux_under_blade; paper: all)")
      ->delimiter(',');
  st->add_option("--truth-replicates", so->truth_replicates, "seeds of each hidden-truth simulation (default 2)")
      ->check(CLI::Range(1, 100));
  st->add_option("--withheld-truth-replicates", so->withheld_truth_replicates,
                 "seeds of the hidden truth at the withheld gap (default 0: as --truth-replicates)")
      ->check(CLI::Range(0, 100));
  st->add_option("--out", *sout, "output folder (selftest.json, selftest.md, trial*/)")->required();
  st->callback([sa, so, sout, shidden, sgaps, sseed, sobs] {
    const scene::Scene s = model_scene(*sa);
    gap::SelftestOptions o = *so;
    o.observables = rig_observables(*sobs, sa->fidelity);
    o.seed = *sseed;
    o.gaps = *sgaps;
    o.diagnose = diag_options(*sa);
    if (!shidden->empty()) o.hidden = gap::parse_effect_list(*shidden);
    for (double g : o.gaps) gap::check_condition(s, g, o.speed, "--gaps");
    auto sim = make_sim(*sa);
    const gap::SelftestResult r = gap::selftest(s, o, *sim, *sout);
    fs::create_directories(*sout);
    write_file_atomic(*sout + "/selftest.json", r.json.dump(2) + "\n");
    write_file_atomic(*sout + "/selftest.md", r.markdown);
    std::printf("gap selftest: named %d of %d; median withheld shrink %s; %.0f s -> %s\n", r.json["named"].get<int>(),
                o.trials, r.json["median_withheld_shrink"].dump().c_str(), r.json["wall_seconds"].get<double>(),
                sout->c_str());
  });
  auto pa = std::make_shared<SimArgs>();
  auto po = std::make_shared<gap::PowerOptions>();
  auto pstr = std::make_shared<std::vector<std::string>>();
  auto pout = std::make_shared<std::string>();
  CLI::App* pw = gapc->add_subcommand(
      "power", "how large a trace each effect leaves in data of this design, and how many seeds would make it detectable");
  add_sim_options(pw, *pa, false, false, false);
  pw->add_option("--strength", *pstr,
                 "NAME=S1,S2,...: the strengths tried for an effect (repeatable; default: the self-test's draw "
                 "interval's ends, half and all of the way to the far end of the range)");
  pw->add_option("--seeds", po->seeds, "seeds per strength and of the baseline (default 8)")->check(CLI::Range(2, 1000));
  pw->add_option("--gaps", po->gaps, "gaps (default 1.5 2.5: the self-test's calibration gaps)");
  pw->add_option("--truth-replicates", po->design.truth_replicates, "the design judged: truth seeds per condition (default 2)")
      ->check(CLI::Range(1, 1000));
  pw->add_option("--replicates", po->design.replicates, "the design judged: model seeds per response point (default 5)")
      ->check(CLI::Range(1, 1000));
  pw->add_option("--noise", po->design.noise_rel, "the design judged: relative measurement noise (default 0.03)")
      ->check(CLI::Range(0.0, 10.0));
  auto pobs = std::make_shared<std::vector<std::string>>();
  pw->add_option("--observables", *pobs,
                 "the design judged: the observables the data hold; 'all': every one (default: the self-test's rig, "
                 "at --fidelity fast all but heap_angle_deg and ux_under_blade)")
      ->delimiter(',');
  pw->add_option("--out", *pout, "output folder (power.json, power.md)")->required();
  pw->callback([pa, po, pstr, pout, pobs] {
    const scene::Scene s = model_scene(*pa);
    gap::PowerOptions o = *po;
    o.design.observables = rig_observables(*pobs, pa->fidelity);
    if (!pa->effects.empty()) o.effects = gap::parse_effect_list(pa->effects);
    for (const auto& arg : *pstr) {
      const auto eq = arg.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
        throw InputError("gap power --strength '" + arg + "': expected NAME=S1,S2,... (e.g. stiffness=3.16,10)");
      std::vector<double> v;
      std::string rest = arg.substr(eq + 1);
      size_t at = 0;
      while (at <= rest.size()) {
        const size_t comma = std::min(rest.find(',', at), rest.size());
        const std::string tok = rest.substr(at, comma - at);
        char* end = nullptr;
        const double x = std::strtod(tok.c_str(), &end);
        if (tok.empty() || *end != '\0' || !std::isfinite(x))
          throw InputError("gap power --strength '" + arg + "': '" + tok + "' is not a number");
        v.push_back(x);
        at = comma + 1;
      }
      o.strengths.push_back({arg.substr(0, eq), v});
    }
    auto sim = make_sim(*pa);
    const gap::PowerStudy r = gap::power_study(s, o, *sim);
    fs::create_directories(*pout);
    write_file_atomic(*pout + "/power.json", r.json.dump(1) + "\n");
    write_file_atomic(*pout + "/power.md", r.markdown);
    int undetectable = 0;
    for (const auto& e : r.json["effects"]) undetectable += !e["detectable"].get<bool>();
    std::printf("gap power: %zu effect strengths, %d below the detection limit of the design; %d simulations run -> %s\n",
                r.json["effects"].size(), undetectable, sim->runs_done(), pout->c_str());
  });
}

const CommandRegistrar reg("gap", &add_gap);

}  // namespace
}  // namespace spreadlab::app
