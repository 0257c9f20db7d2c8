#include "engine/gap/power.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "engine/gap/diagnose.h"
#include "engine/gap/selftest.h"
#include "engine/gap/stats.h"
#include "engine/util/errors.h"

namespace spreadlab::gap {

namespace {

struct Group {
  double mean = 0, sd = 0;
  int n = 0;
};

// Per point key: mean, sd and count over the runs (combine_runs, without its floors), of the
// observables in `only` (empty: all).
std::map<std::string, Group> groups_of(const std::vector<RunObservables>& runs, const std::vector<std::string>& only) {
  std::map<std::string, Group> out;
  std::vector<Observation> items = combine_runs(runs, 0.0, false).items;
  keep_observables(items, only);
  for (const auto& o : items) out[o.key()] = {o.value, o.spread, o.n};
  return out;
}

// sigma^2 of the design at a point with one-run variance v and mean m, T truth seeds and R
// model seeds (T or R <= 0: infinitely many)
double design_sigma2(double v, double m, int T, int R, double noise_rel) {
  const double se_t = std::max(T > 0 ? std::sqrt(v / T) : 0.0, kTruthRelFloor * std::abs(m));
  const double meas = std::max(noise_rel * std::abs(m), 0.5 * se_t);
  return se_t * se_t + meas * meas + (R > 0 ? v / R : 0.0);
}

struct Signal {
  double s = 0, se = 0;
};

// S and its standard error with T truth and R model seeds: per point the unbiased shift^2
// estimate over sigma^2, whose variance is 4 d^2 tau^2 + 2 tau^4 (d^2 taken as max(estimate, 0))
Signal signal_at(const std::vector<PointShift>& pts, int T, int R, double noise_rel) {
  Signal out;
  double var = 0;
  for (const auto& p : pts) {
    const double s2 = design_sigma2(p.sd * p.sd, p.base, T, R, noise_rel);
    if (s2 <= 0) continue;
    out.s += p.shift2 / s2;
    var += (4 * std::max(p.shift2, 0.0) * p.tau2 + 2 * p.tau2 * p.tau2) / (s2 * s2);
  }
  out.se = std::sqrt(var);
  return out;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

PowerEstimate estimate_power(const std::vector<RunObservables>& base, const std::vector<RunObservables>& effect,
                             const PowerDesign& d, int max_seeds) {
  PowerEstimate e;
  const auto gb = groups_of(base, d.observables), ge = groups_of(effect, d.observables);
  // seeds per condition: runs over conditions (every point of a full group has this many)
  int nb = 0, ne = 0;
  for (const auto& [k, g] : gb) nb = std::max(nb, g.n);
  for (const auto& [k, g] : ge) ne = std::max(ne, g.n);
  e.seeds_base = nb;
  e.seeds_effect = ne;
  if (nb < 2 || ne < 2) throw InputError("gap power: at least 2 seeds per group are needed for a spread");
  for (const auto& [k, b] : gb) {
    auto it = ge.find(k);
    if (it == ge.end() || b.n != nb || it->second.n != ne) continue;  // missing from some run
    const Group& x = it->second;
    PointShift p;
    p.key = k;
    p.base = b.mean;
    p.effect = x.mean;
    const double v = ((nb - 1) * b.sd * b.sd + (ne - 1) * x.sd * x.sd) / (nb + ne - 2);
    p.sd = std::sqrt(v);
    p.tau2 = v * (1.0 / nb + 1.0 / ne);
    const double dm = x.mean - b.mean;
    p.shift2 = dm * dm - p.tau2;
    p.sigma = std::sqrt(design_sigma2(v, b.mean, d.truth_replicates, d.replicates, d.noise_rel));
    e.points.push_back(p);
  }
  e.n_points = static_cast<int>(e.points.size());
  const Signal at = signal_at(e.points, d.truth_replicates, d.replicates, d.noise_rel);
  e.signal2 = at.s;
  e.signal2_se = at.se;
  e.signal2_limit = detectable_signal2(std::max(e.n_points, 1), d.power);
  e.signal2_infinite_seeds = signal_at(e.points, 0, 0, d.noise_rel).s;
  for (int k : {2, 3, 5, 10, 20, 50}) {
    const Signal sk = signal_at(e.points, k, k, d.noise_rel);
    e.at_seeds.push_back({k, sk.s, sk.se});
  }
  for (int k = 1; k <= max_seeds && (e.seeds_needed < 0 || e.seeds_needed_at_least < 0); ++k) {
    const Signal sk = signal_at(e.points, k, k, d.noise_rel);
    if (e.seeds_needed < 0 && sk.s >= e.signal2_limit) e.seeds_needed = k;
    if (e.seeds_needed_at_least < 0 && sk.s + 1.645 * sk.se >= e.signal2_limit) e.seeds_needed_at_least = k;
  }
  return e;
}

std::vector<double> default_power_strengths(const scene::Scene& base, const Effect& e, double min_fraction) {
  if (e.discrete) return {strength_towards_far_end(base, e, 1.0)};
  return {strength_towards_far_end(base, e, min_fraction), strength_towards_far_end(base, e, 1.0)};
}

PowerStudy power_study(const scene::Scene& base, const PowerOptions& o, Simulator& sim) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.seeds < 2) throw InputError("gap power: --seeds must be at least 2 (a spread needs two)");
  if (o.gaps.empty()) throw InputError("gap power: --gaps is empty");
  check_observable_names(o.design.observables, "gap power --observables");
  for (double g : o.gaps) check_condition(base, g, o.speed, "gap power --gaps");
  std::vector<const Effect*> effs = o.effects.empty() ? parse_effect_list("") : o.effects;
  for (const auto& [name, v] : o.strengths) {
    const Effect* e = &effect_named(name, "gap power --strength");
    if (std::find(effs.begin(), effs.end(), e) == effs.end()) effs.push_back(e);
    for (double s : v)
      if (!(s >= e->lo && s <= e->hi))
        throw InputError("gap power --strength " + name + ": " + fmt("%g", s) + " is outside its range [" +
                         fmt("%g", e->lo) + ", " + fmt("%g", e->hi) + "]");
  }
  auto runs_of = [&](const scene::Scene& s, const std::string& what) {
    std::vector<scene::Scene> sc;
    for (int r = 0; r < o.seeds; ++r)  // seed outer: the conditions of one seed share a bed
      for (double g : o.gaps) sc.push_back(condition_scene(s, g, o.speed, 200000 + r));
    return sim.run(sc, what);
  };
  const auto base_runs = runs_of(base, "power: baseline");
  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream md;
  const PowerDesign& d = o.design;
  md << "# Power of the design against each effect (`spreadlab gap power`)\n\n"
     << o.seeds << " seeds per strength and of the baseline, at gaps";
  for (double g : o.gaps) md << " " << g;
  md << " D; the design judged: " << d.truth_replicates << " truth seeds, " << d.replicates
     << " model seeds per response point, measurement noise " << 100 * d.noise_rel << " %, observables ";
  if (d.observables.empty()) md << "all";
  for (size_t i = 0; i < d.observables.size(); ++i) md << (i ? ", " : "") << d.observables[i];
  md << ". S is the signal the effect leaves (sum of squared shifts over the design's sigma^2, its seed noise "
        "taken out), S* the signal at which the BIC test against the baseline passes with power "
     << d.power << ". An effect with S < S* cannot be named from such data by any method. +-: the standard "
        "error of S (a lower bound: the points of a run are correlated). S(k): truth and model both with k seeds. "
        "Seeds needed: the least k with S(k) >= S*; at least: the least k with S(k) + 1.645 se >= S*, the fewest "
        "that could do it given these runs.\n\n"
     << "| effect | strength | points | S | +- | S* | detectable | S(5) | S(10) | S(20) | seeds needed | at least | largest shifts (shift / sd of one run) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Effect* e : effs) {
    std::vector<double> ss = default_power_strengths(base, *e, o.min_fraction);
    for (const auto& [name, v] : o.strengths)
      if (name == e->name) ss = v;
    for (double s : ss) {
      char what[160];
      std::snprintf(what, sizeof what, "power: %s = %g", e->name.c_str(), s);
      const auto runs = runs_of(with_effect(base, *e, s), what);
      const PowerEstimate est = estimate_power(base_runs, runs, d);
      std::vector<const PointShift*> big;
      for (const auto& p : est.points) big.push_back(&p);
      std::sort(big.begin(), big.end(), [](const PointShift* a, const PointShift* b) {
        return std::abs(a->effect - a->base) / std::max(a->sd, 1e-300) > std::abs(b->effect - b->base) / std::max(b->sd, 1e-300);
      });
      nlohmann::json pts = nlohmann::json::array();
      for (const auto& p : est.points)
        pts.push_back({{"point", p.key}, {"base", p.base}, {"effect", p.effect}, {"sd", p.sd}, {"shift2", p.shift2}, {"sigma", p.sigma}});
      const bool det = est.signal2 >= est.signal2_limit;
      nlohmann::json by_k = nlohmann::json::array();
      for (const auto& a : est.at_seeds) by_k.push_back({{"seeds", a.k}, {"signal2", a.signal2}, {"se", a.se}});
      auto count = [](int k) { return k >= 0 ? nlohmann::json(k) : nlohmann::json(nullptr); };
      rows.push_back({{"effect", e->name}, {"strength", s}, {"n_points", est.n_points}, {"seeds", o.seeds},
                      {"signal2", est.signal2}, {"signal2_se", est.signal2_se}, {"signal2_limit", est.signal2_limit},
                      {"detectable", det}, {"signal2_infinite_seeds", est.signal2_infinite_seeds}, {"signal2_by_seeds", by_k},
                      {"seeds_needed", count(est.seeds_needed)}, {"seeds_needed_at_least", count(est.seeds_needed_at_least)},
                      {"points", pts}});
      auto sk = [&](int k) {
        for (const auto& a : est.at_seeds)
          if (a.k == k) return fmt("%.1f", a.signal2) + " +- " + fmt("%.1f", a.se);
        return std::string("-");
      };
      auto cnt = [](int k) { return k >= 0 ? std::to_string(k) : std::string("> 1000"); };
      md << "| " << e->name << " | " << fmt("%.4g", s) << " | " << est.n_points << " | " << fmt("%.1f", est.signal2) << " | "
         << fmt("%.1f", est.signal2_se) << " | " << fmt("%.1f", est.signal2_limit) << " | " << (det ? "yes" : "**no**") << " | "
         << sk(5) << " | " << sk(10) << " | " << sk(20) << " | " << cnt(est.seeds_needed) << " | " << cnt(est.seeds_needed_at_least) << " | ";
      for (size_t i = 0; i < std::min<size_t>(3, big.size()); ++i)
        md << (i ? ", " : "") << big[i]->key << " " << fmt("%+.2f", (big[i]->effect - big[i]->base) / std::max(big[i]->sd, 1e-300));
      md << " |\n";
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j = {{"seeds", o.seeds}, {"gaps", o.gaps}, {"speed", o.speed},
                      {"design", {{"truth_replicates", d.truth_replicates}, {"replicates", d.replicates},
                                  {"noise_rel", d.noise_rel}, {"power", d.power}, {"truth_rel_floor", kTruthRelFloor},
                                  {"observables", d.observables}}},
                      {"effects", rows}, {"simulations_run", sim.runs_done()}, {"wall_seconds", wall}};
  md << "\n" << sim.runs_done() << " simulations run (the rest from the cache), " << fmt("%.0f", wall) << " s.\n";
  return {j, md.str()};
}

}  // namespace spreadlab::gap
