#include "engine/gap/selftest.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>

#include "engine/scene/powder.h"

namespace spreadlab::gap {

namespace {
double gauss(std::mt19937_64& g) {
  const double u1 = std::max(powder::uniform01(g), 1e-300), u2 = powder::uniform01(g);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}
double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

std::vector<std::string> default_selftest_observables(const std::string& fidelity) {
  if (fidelity != "fast") return {};
  std::vector<std::string> v;
  for (const auto& i : observables())
    if (i.name != "heap_angle_deg" && i.name != "ux_under_blade") v.push_back(i.name);
  return v;
}

Observations synthetic_observations(const std::vector<RunObservables>& runs, double noise_rel, unsigned long long seed,
                                    bool pool_spread) {
  Observations o = combine_runs(runs, kTruthRelFloor, pool_spread);
  std::mt19937_64 g(seed);
  for (auto& ob : o.items) {
    // the measurement's own uncertainty: noise_rel of the value, at least the counting floor
    // combine_runs used (which is part of ob.sigma already)
    const double meas = std::max(noise_rel * std::abs(ob.value), 0.5 * ob.sigma);
    ob.value += meas * gauss(g);
    ob.sigma = std::sqrt(ob.sigma * ob.sigma + meas * meas);
  }
  o.description = "synthetic (gap selftest)";
  return o;
}

SelftestResult selftest(const scene::Scene& base, const SelftestOptions& opt, Simulator& sim, const std::string& trial_dir) {
  const auto t_start = std::chrono::steady_clock::now();
  check_observable_names(opt.observables, "gap selftest --observables");
  std::vector<const Effect*> cands = opt.diagnose.effects;
  if (cands.empty()) cands = parse_effect_list("");  // the default candidates
  std::vector<const Effect*> hidden = opt.hidden.empty() ? cands : opt.hidden;
  std::mt19937_64 rng(opt.seed);
  nlohmann::json trials = nlohmann::json::array();
  nlohmann::json confusion = nlohmann::json::object();
  int named = 0, n_detectable = 0, named_detectable = 0;
  // named alone: blamed with no effect reported beside it (the stricter count; `named` also
  // counts a truth among the effects reported as not distinguished, as the rule says)
  int named_alone = 0;
  double set_sizes = 0;
  // shrinks_beyond_noise: the trials whose withheld data showed a gap beyond their noise (only
  // there can a fit shrink one; elsewhere the fraction is noise over noise), a second figure
  // beside the median over every trial that blamed an effect
  std::vector<double> shrinks, shrinks_beyond_noise, rel_errors;
  std::ostringstream md;
  // "baseline chi2": the calibration misfit of the model without the hidden effect over its n
  // points; near n, the effect hid inside the noise and "none" is what the data support
  // "detectable": the hidden strength is beyond the detection limit that the diagnosis reports for
  // that effect in these data (diagnose.cpp, stats.h detection_limits); when it is not, no
  // diagnosis of these data could name it
  md << "| trial | hidden | strength | baseline chi2 / n | detectable | named | fitted | interval | confounded | withheld shrink |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int t = 0; t < opt.trials; ++t) {
    const Effect* e = hidden[static_cast<size_t>(powder::uniform01(rng) * hidden.size()) % hidden.size()];
    // towards the far end of the range (the side with more room)
    const double b = e->baseline ? e->baseline(base) : e->off;
    const double f = opt.min_fraction + (1 - opt.min_fraction) * powder::uniform01(rng);
    const double s = strength_towards_far_end(base, *e, f);
    // hidden truth: seeds far from the diagnosis's
    std::vector<scene::Scene> truth;
    const scene::Scene hs = with_effect(base, *e, s);
    for (size_t k = 0; k < opt.gaps.size(); ++k) {
      const bool withheld = opt.gaps.size() >= 2 && k + 1 == opt.gaps.size();
      const int reps = withheld && opt.withheld_truth_replicates > 0 ? opt.withheld_truth_replicates : opt.truth_replicates;
      for (int r = 0; r < reps; ++r) truth.push_back(condition_scene(hs, opt.gaps[k], opt.speed, 100000 + 1000 * t + r));
    }
    char what[128];
    std::snprintf(what, sizeof what, "trial %d/%d: hidden truth", t + 1, opt.trials);
    const auto runs = sim.run(truth, what);
    Observations real = synthetic_observations(runs, opt.noise_rel, opt.seed * 7919 + t, opt.pool_truth_spread);
    keep_observables(real.items, opt.observables);
    DiagnoseOptions d = opt.diagnose;
    d.effects = cands;
    if (opt.gaps.size() >= 2) {
      char w[64];
      std::snprintf(w, sizeof w, "gap_over_D=%g", opt.gaps.back());
      d.withhold = w;
    } else {
      d.withhold = "";
    }
    const Diagnosis dg = diagnose(real, base, d, sim);
    if (!trial_dir.empty()) dg.files.write(trial_dir + "/trial" + std::to_string(t + 1));
    const bool ok = dg.best_effect == e->name ||
                    std::find(dg.confounded_with.begin(), dg.confounded_with.end(), e->name) != dg.confounded_with.end();
    named += ok;
    named_alone += dg.best_effect == e->name && dg.confounded_with.empty();
    set_sizes += dg.best_effect == "none" ? 0.0 : 1.0 + static_cast<double>(dg.confounded_with.size());
    if (!confusion.contains(e->name)) confusion[e->name] = nlohmann::json::object();
    confusion[e->name][dg.best_effect] = confusion[e->name].value(dg.best_effect, 0) + 1;
    double shrink = std::nan("");
    std::optional<bool> held_gap;  // the withheld data's gap beyond their noise (stats.h)
    const auto& sh = dg.report["shrink"];
    if (sh.contains("withheld") && sh["withheld"].is_object()) {
      shrink = sh["withheld"]["fraction"];
      held_gap = sh["withheld"].value("gap_beyond_noise", true);
    }
    if (std::isfinite(shrink)) shrinks.push_back(shrink);
    if (std::isfinite(shrink) && held_gap && *held_gap) shrinks_beyond_noise.push_back(shrink);
    nlohmann::json tr = {{"hidden_effect", e->name}, {"hidden_strength", s}, {"best_effect", dg.best_effect},
                         {"named_correctly", ok}, {"confounded_with", dg.confounded_with}};
    if (dg.best_effect == e->name) {
      tr["strength"] = dg.best_strength;
      tr["strength_ci"] = dg.report["best_strength_ci"];
      const double err = e->log_scale ? std::log(dg.best_strength / s) : (dg.best_strength - s) / (e->hi - e->lo);
      tr["strength_error"] = err;
      tr["strength_error_kind"] = e->log_scale ? "log(fitted/true)" : "(fitted-true)/range";
      rel_errors.push_back(std::abs(err));
    }
    tr["withheld_shrink"] = std::isfinite(shrink) ? nlohmann::json(shrink) : nlohmann::json(nullptr);
    tr["withheld_gap_beyond_noise"] = held_gap ? nlohmann::json(*held_gap) : nlohmann::json(nullptr);
    if (held_gap) tr["withheld_p_before"] = sh["withheld"]["p_before"];
    // how visible the hidden effect was: the baseline's calibration misfit and its point count
    // (about n when the effect moves nothing beyond the noise: "none" is then the right answer)
    for (const auto& a : dg.report["attribution"])
      if (a.value("effect", "") == "none") tr["baseline_chi2_calibration"] = a["chi2"];
    tr["n_calibration"] = dg.report["n_calibration"];
    std::optional<bool> detectable;
    for (const auto& a : dg.report["attribution"])
      if (a.value("effect", "") == e->name) {
        const bool up = s > b;
        const auto& lim = a[up ? "detectable_above" : "detectable_below"];
        detectable = lim.is_number() && (up ? s >= lim.get<double>() : s <= lim.get<double>());
      }
    tr["detectable"] = detectable ? nlohmann::json(*detectable) : nlohmann::json(nullptr);
    if (detectable && *detectable) {
      ++n_detectable;
      named_detectable += ok;
    }
    tr["calibration_shrink"] = sh.contains("calibration") ? sh["calibration"]["fraction"] : nlohmann::json(nullptr);
    trials.push_back(tr);
    char line[1024];  // a wide confounded set and the shrink note fit
    const double b_chi2 = tr.value("baseline_chi2_calibration", std::nan(""));
    const int n_cal = tr.value("n_calibration", 0);
    std::snprintf(line, sizeof line, "| %d | %s | %.4g | %.1f / %d | %s | %s%s | %.4g | %s | %s | %s |\n", t + 1, e->name.c_str(),
                  s, b_chi2, n_cal, detectable ? (*detectable ? "yes" : "no") : "-", dg.best_effect.c_str(), ok ? " (yes)" : " (no)", dg.best_strength,
                  dg.report.contains("best_strength_ci") ? dg.report["best_strength_ci"].dump().c_str() : "-",
                  nlohmann::json(dg.confounded_with).dump().c_str(),
                  std::isfinite(shrink) ? (std::to_string(static_cast<int>(std::round(100 * shrink))) + " %" +
                                           (held_gap && !*held_gap ? " (no withheld gap beyond noise)" : ""))
                                              .c_str()
                                        : "-");
    md << line;
    std::fprintf(stderr, "gap selftest: trial %d/%d: hidden %s=%.4g -> %s (%s)\n", t + 1, opt.trials, e->name.c_str(), s,
                 dg.best_effect.c_str(), ok ? "named" : "missed");
  }
  SelftestResult r;
  r.json["trials"] = trials;
  // what the synthetic rig measured (empty: every observable the runs give)
  r.json["observables"] = opt.observables;
  r.json["confusion"] = confusion;
  r.json["named"] = named;
  r.json["named_alone"] = named_alone;
  r.json["mean_blamed_set_size"] = opt.trials > 0 ? set_sizes / opt.trials : 0.0;  // 0 for "none"
  r.json["n_trials"] = opt.trials;
  r.json["n_detectable"] = n_detectable;
  r.json["named_detectable"] = named_detectable;
  r.json["median_withheld_shrink"] = shrinks.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(shrinks));
  r.json["n_withheld_gap_beyond_noise"] = static_cast<int>(shrinks_beyond_noise.size());
  r.json["median_withheld_shrink_beyond_noise"] =
      shrinks_beyond_noise.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(shrinks_beyond_noise));
  r.json["median_abs_strength_error"] = rel_errors.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(rel_errors));
  r.json["simulations_run"] = sim.runs_done();
  r.json["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::ostringstream head;
  head << "# gap selftest\n\nNamed " << named << " of " << opt.trials << " (" << named_detectable << " of the "
       << n_detectable << " whose hidden effect was beyond the detection limit of its data; " << named_alone
       << " named alone, with no effect reported as not distinguished from it; blamed set "
       << (opt.trials > 0 ? set_sizes / opt.trials : 0.0) << " effects on average); median withheld shrink "
       << (shrinks.empty() ? std::string("-") : std::to_string(median(shrinks))) << " over the " << shrinks.size()
       << " trials that blamed an effect, "
       << (shrinks_beyond_noise.empty() ? std::string("-") : std::to_string(median(shrinks_beyond_noise)))
       << " over the " << shrinks_beyond_noise.size()
       << " of them whose withheld data showed a gap beyond their noise (p <= 0.05; elsewhere no fit has a gap to "
          "shrink); "
       << sim.runs_done()
       << " simulations run.\n\n";
  if (!opt.observables.empty()) {
    head << "The synthetic data hold only:";
    for (const auto& o : opt.observables) head << " " << o;
    head << ".\n\n";
  }
  r.markdown = head.str() + md.str();
  return r;
}

}  // namespace spreadlab::gap
