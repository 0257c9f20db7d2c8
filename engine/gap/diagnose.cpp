#include "engine/gap/diagnose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "engine/gap/plots.h"
#include "engine/gap/stats.h"
#include "engine/scene/spreading_case.h"
#include "engine/util/errors.h"

namespace spreadlab::gap {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-12; }

std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

struct Condition {
  double gap, speed;
  bool calibration = false;  // holds at least one calibration observation
};

double value_of(const RunObservables& r, const Observation& o) {
  if (!same(r.gap_over_D, o.gap_over_D) || !same(r.speed, o.speed)) return kNaN;
  if (o.at_over_D) {
    auto it = r.profile.find(o.observable);
    if (it == r.profile.end()) return kNaN;
    for (const auto& [at, v] : it->second)
      if (same(at, *o.at_over_D)) return v;
    return kNaN;
  }
  auto it = r.scalar.find(o.observable);
  return it == r.scalar.end() ? kNaN : it->second;
}

// The sum of the attribution's misfit (stats.h Misfit) over the finite z where use[i] (z from
// the real sigma sr and the simulated e), and their count: chi^2 for the default Misfit.
double loss_over(const std::vector<double>& z, const std::vector<double>& sr, const std::vector<double>& e,
                 const std::vector<bool>& use, const Misfit& misfit, int* n = nullptr) {
  double c = 0;
  int k = 0;
  for (size_t i = 0; i < z.size(); ++i)
    if (use[i] && std::isfinite(z[i])) {
      c += misfit(i, z[i], sr[i], e[i]);
      ++k;
    }
  if (n) *n = k;
  return c;
}
// chi^2 itself: the default Misfit never reads the sigmas, so z stands in for them
double chi2_over(const std::vector<double>& z, const std::vector<bool>& use, int* n = nullptr) {
  return loss_over(z, z, z, use, Misfit{}, n);
}

}  // namespace

scene::Scene condition_scene(const scene::Scene& base, double gap, double speed, long long seed) {
  scene::Scene s = base;
  s.set_value("blade.gap_over_D", gap, "observations");
  s.set_value("blade.speed", speed, "observations");
  s.set_value("run.seed", static_cast<long long>(seed), "gap replicates");
  return s;
}

void check_condition(const scene::Scene& base, double gap, double speed, const std::string& where) {
  try {
    scene::Scene s = condition_scene(base, gap, speed, base.integer("run.seed"));
    scene::Scene small = s;
    small.set_value("powder.clumps", 4LL, "check");
    const auto powder = scene::sample_case_powder(small);
    const Model m = scene::build_model(small, powder);
    scene::case_params(s, m);
  } catch (const InputError& e) {
    throw InputError(where + ": the scene cannot run gap_over_D=" + g(gap) + ", speed=" + g(speed) + ": " + e.what());
  }
}

void sim_stats(const Observations& o, const std::vector<RunObservables>& runs, std::vector<double>& mean,
               std::vector<double>& sd, std::vector<int>* count) {
  mean.assign(o.items.size(), kNaN);
  sd.assign(o.items.size(), kNaN);
  if (count) count->assign(o.items.size(), 0);
  for (size_t i = 0; i < o.items.size(); ++i) {
    std::vector<double> v;
    double T = 0;
    for (const auto& r : runs) {
      const double x = value_of(r, o.items[i]);
      if (std::isfinite(x)) {
        v.push_back(x);
        T = r.window_s;
      }
    }
    if (v.empty()) continue;
    double m = 0;
    for (double x : v) m += x;
    m /= v.size();
    double var = 0;
    for (double x : v) var += (x - m) * (x - m);
    mean[i] = m;
    if (count) (*count)[i] = static_cast<int>(v.size());
    // the spread of a few seeds can be 0 for a discrete observable: floor it at its resolution
    const double res = resolution_sd(o.items[i].observable, m, T);
    sd[i] = v.size() > 1 ? std::max(std::sqrt(var / (v.size() - 1)), res) : (res > 0 ? res : kNaN);
  }
}

std::vector<bool> withheld_mask(const Observations& o, const std::string& spec, std::string* desc) {
  std::vector<bool> w(o.items.size(), false);
  std::set<std::pair<double, double>> conds;
  for (const auto& ob : o.items) conds.insert({ob.gap_over_D, ob.speed});
  if (spec == "none") {
    if (desc) *desc = "nothing withheld";
    return w;
  }
  if (spec.empty()) {
    if (conds.size() >= 2) {  // the largest gap (at the last speed)
      double gmax = 0;
      for (const auto& c : conds) gmax = std::max(gmax, c.first);
      for (size_t i = 0; i < w.size(); ++i) w[i] = same(o.items[i].gap_over_D, gmax);
      if (desc) *desc = "default: the conditions at gap_over_D=" + g(gmax);
    } else {  // one condition: every other observable of the vocabulary
      std::set<std::string> held;
      bool alt = false;
      for (const auto& info : observables()) {
        if (alt) held.insert(info.name);
        alt = !alt;
      }
      std::string names;
      for (size_t i = 0; i < w.size(); ++i) w[i] = held.count(o.items[i].observable) > 0;
      for (const auto& h : held) names += (names.empty() ? "" : ",") + h;
      if (desc) *desc = "default (one condition): observables " + names;
    }
  } else {
    const auto eq = spec.find('=');
    if (eq == std::string::npos) throw InputError("--withhold: expected KEY=V1,V2,... (KEY: gap_over_D, speed, observable)");
    const std::string key = spec.substr(0, eq);
    std::vector<std::string> vals;
    std::stringstream ss(spec.substr(eq + 1));
    for (std::string t; std::getline(ss, t, ',');)
      if (!t.empty()) vals.push_back(t);
    if (vals.empty()) throw InputError("--withhold: no values after '" + key + "='");
    for (const auto& v : vals) {
      bool hit = false;
      for (size_t i = 0; i < w.size(); ++i) {
        const auto& ob = o.items[i];
        bool m = false;
        if (key == "observable") {
          if (!find_observable(v)) throw InputError("--withhold: unknown observable '" + v + "'");
          m = ob.observable == v;
        } else if (key == "gap_over_D" || key == "speed") {
          double x = 0;
          try {
            x = std::stod(v);
          } catch (...) {
            throw InputError("--withhold: '" + v + "' is not a number");
          }
          m = same(key == "speed" ? ob.speed : ob.gap_over_D, x);
        } else {
          throw InputError("--withhold: unknown key '" + key + "' (known: gap_over_D, speed, observable)");
        }
        if (m) w[i] = hit = true;
      }
      if (!hit) throw InputError("--withhold: no observation has " + key + "=" + v);
    }
    if (desc) *desc = spec;
  }
  if (std::all_of(w.begin(), w.end(), [](bool b) { return b; }))
    throw InputError("--withhold: every observation would be withheld; nothing left to fit");
  return w;
}

Diagnosis diagnose(const Observations& real, const scene::Scene& base, const DiagnoseOptions& opt_in, Simulator& sim) {
  DiagnoseOptions opt = opt_in;
  if (opt.effects.empty())
    opt.effects = parse_effect_list("");  // the default candidates
  opt.baseline_replicates = std::max(2, opt.baseline_replicates);
  opt.replicates = std::max(1, opt.replicates);
  const size_t N = real.items.size();

  // conditions
  std::vector<Condition> conds;
  std::string wdesc;
  const std::vector<bool> W = withheld_mask(real, opt.withhold, &wdesc);
  for (size_t i = 0; i < N; ++i) {
    const auto& ob = real.items[i];
    auto it = std::find_if(conds.begin(), conds.end(),
                           [&](const Condition& c) { return same(c.gap, ob.gap_over_D) && same(c.speed, ob.speed); });
    if (it == conds.end()) {
      check_condition(base, ob.gap_over_D, ob.speed, "observations[" + std::to_string(i) + "]");
      conds.push_back({ob.gap_over_D, ob.speed, false});
      it = conds.end() - 1;
    }
    if (!W[i]) it->calibration = true;
  }
  std::vector<double> y(N), sy(N);
  for (size_t i = 0; i < N; ++i) {
    y[i] = real.items[i].value;
    sy[i] = real.items[i].sigma;
  }
  // first_seed: the baseline and the responses use opt.seed...; the confirmation and the shrink
  // use seeds of their own (kFreshSeeds), so that a fit at a simulated strength (a range edge) is
  // checked on new runs, not on the very runs it was fitted to.
  constexpr long long kFreshSeeds = 1000;
  auto scenes_for = [&](const scene::Scene& s, int reps, bool calib_only, long long first_seed = 0) {
    std::vector<scene::Scene> v;
    for (const auto& c : conds) {
      if (calib_only && !c.calibration) continue;
      for (int r = 0; r < reps; ++r) v.push_back(condition_scene(s, c.gap, c.speed, opt.seed + first_seed + r));
    }
    return v;
  };

  // baseline
  std::vector<double> m0, sd;
  std::vector<int> n0;
  sim_stats(real, sim.run(scenes_for(base, opt.baseline_replicates, false), "baseline"), m0, sd, &n0);
  std::vector<bool> valid(N), calib(N), held(N);
  for (size_t i = 0; i < N; ++i) {
    valid[i] = std::isfinite(m0[i]);
    calib[i] = valid[i] && !W[i];
    held[i] = valid[i] && W[i];
  }

  // every effect's response grid in one batch (so `jobs` simulations run at a time); run before
  // the noise is estimated, because the noise pools their replicates too (below)
  struct Cand {
    const Effect* e;
    Response r;
    Fit fit;
    double b;  // baseline strength
    double bic_v;
    std::vector<double> sig;
    DetectionLimits detect;  // the strengths these data could tell from the baseline
  };
  struct Pending {
    size_t cand, k, first, count;
  };
  std::vector<Cand> cands;
  std::vector<Pending> pending;
  std::vector<scene::Scene> batch;
  std::vector<std::vector<bool>> at_base;  // per candidate and grid strength: the baseline itself
  for (const Effect* e : opt.effects) {
    Cand c{e, {}, {}, e->baseline ? e->baseline(base) : e->off, 0, {}, {}};
    c.r.log_scale = e->log_scale;
    c.r.discrete = e->discrete;
    at_base.emplace_back();
    for (double s : e->grid(base, opt.grid_points)) {
      c.r.strengths.push_back(s);
      const bool is_base = e->log_scale ? std::abs(std::log(s / c.b)) < 1e-9 : std::abs(s - c.b) <= 1e-9 * (e->hi - e->lo);
      c.r.mean.push_back(m0);
      at_base.back().push_back(is_base);
      if (is_base) continue;
      const auto sc = scenes_for(with_effect(base, *e, s), opt.replicates, true);
      pending.push_back({cands.size(), c.r.strengths.size() - 1, batch.size(), sc.size()});
      batch.insert(batch.end(), sc.begin(), sc.end());
    }
    cands.push_back(std::move(c));
  }
  const auto results = sim.run(batch, "responses");

  // The simulation noise: the within-group variance of every replicated group of this
  // diagnosis (the baseline at each condition, and each effect strength at each calibration
  // condition), weighted by its degrees of freedom and, with pool_noise, pooled over the
  // conditions per observable (and profile point, speed). Why: the baseline alone has C (B - 1)
  // degrees of freedom (6 on the fast-tier self-test, 70 with the responses); the responses of
  // the seed-5 self-test (~180 degrees of freedom in all) showed the baseline's estimate 1.3-2.6x
  // low for the layer's mean size, solid fraction and coverage and 1.5-3x high for others, even
  // for effects that hardly act (base friction, stiffness), and a sigma 2x low makes chi^2 chase
  // noise.
  std::vector<double> ss(N, 0.0), dof(N, 0.0);
  auto add_noise = [&](const std::vector<double>& s_i, const std::vector<int>& n_i) {
    for (size_t i = 0; i < N; ++i)
      if (n_i[i] >= 2 && std::isfinite(s_i[i])) {
        ss[i] += (n_i[i] - 1) * s_i[i] * s_i[i];
        dof[i] += n_i[i] - 1;
      }
  };
  add_noise(sd, n0);
  for (const auto& pd : pending) {
    std::vector<double> m, s_i;
    std::vector<int> n_i;
    sim_stats(real, std::vector<RunObservables>(results.begin() + pd.first, results.begin() + pd.first + pd.count), m,
              s_i, &n_i);
    for (size_t i = 0; i < N; ++i)
      if (!std::isfinite(m[i])) m[i] = m0[i];  // withheld conditions are not simulated here
    cands[pd.cand].r.mean[pd.k] = m;
    if (opt.noise_from_responses) add_noise(s_i, n_i);
  }
  // each condition's variance shrunk toward the observable's pool over the conditions
  std::vector<std::string> group(N);
  for (size_t i = 0; i < N; ++i) group[i] = real.items[i].noise_group();
  const ShrunkVariance noise = shrunk_variance(group, ss, dof, opt.noise_pool_dof);
  double noise_dof_min = HUGE_VAL;  // the fewest degrees of freedom behind a simulated observation
  for (size_t i = 0; i < N; ++i) {
    sd[i] = std::sqrt(noise.var[i]);
    if (valid[i]) noise_dof_min = std::min(noise_dof_min, noise.dof[i]);
  }
  if (!std::isfinite(noise_dof_min)) noise_dof_min = 0;  // nothing simulated
  // The real mean's sampling floor: an observation that says it is the mean of n repeats is
  // known no better than the model's own seed scatter at that condition allows, sd / sqrt(n).
  // Why: under the hypothesis that the model is right its runs and the real repeats scatter
  // alike (the two-sample test with a common variance, whose estimate is the model's: tens of
  // degrees of freedom against the data's n - 1); a spread of 2 repeats has one degree of
  // freedom and can be 5x small (the worked case: 0.02 for the layer height at 1.5 D, where the
  // model's seeds scatter by 0.12 at that cohesion), and then one unlucky pair of repeats
  // decides the attribution. Data without n keep their sigma.
  int n_floored = 0;
  if (opt.real_sampling_floor)
    for (size_t i = 0; i < N; ++i)
      if (const int n = real.items[i].n; n >= 1 && valid[i] && sd[i] / std::sqrt(n) > sy[i]) {
        sy[i] = sd[i] / std::sqrt(static_cast<double>(n));
        ++n_floored;
      }
  auto err_of = [&](int reps) {
    std::vector<double> e(N);
    for (size_t i = 0; i < N; ++i) e[i] = sd[i] / std::sqrt(static_cast<double>(reps));
    return e;
  };
  const std::vector<double> e0 = err_of(opt.baseline_replicates), eR = err_of(opt.replicates);
  for (size_t k = 0; k < cands.size(); ++k)
    for (bool is_base : at_base[k]) cands[k].r.err.push_back(is_base ? e0 : eR);
  std::vector<double> z0(N, kNaN);
  for (size_t i = 0; i < N; ++i)
    if (valid[i]) z0[i] = z_score(y[i], sy[i], m0[i], e0[i]);
  int n_cal = 0, n_held = 0, n_valid = 0;
  const double chi2_cal0 = chi2_over(z0, calib, &n_cal), chi2_held0 = chi2_over(z0, held, &n_held);
  const double chi2_all0 = chi2_over(z0, valid, &n_valid);
  // The baseline judged with the sigma_sim of an R-seed point: what a re-simulation (R seeds)
  // is compared with. Comparing it with chi2_cal0 instead would credit a re-simulation for its
  // larger error bar alone (a one-seed re-run of the baseline itself "beat" the baseline).
  std::vector<double> z0R(N, kNaN);
  for (size_t i = 0; i < N; ++i)
    if (valid[i]) z0R[i] = z_score(y[i], sy[i], m0[i], eR[i]);
  const double chi2_cal0R = chi2_over(z0R, calib), chi2_held0R = chi2_over(z0R, held);
  // the attribution's misfit sums (equal to the chi^2 above for the default misfit)
  const double hk = opt.huber_k;
  Misfit attr_misfit;
  attr_misfit.huber_k = hk;
  if (opt.student_t) {
    attr_misfit.dof_real.assign(N, 0.0);
    attr_misfit.dof_sim.assign(N, 0.0);
    for (size_t i = 0; i < N; ++i) {
      // a sigma the floor raised is no longer the spread's estimate: exact
      const bool floored = opt.real_sampling_floor && sy[i] != real.items[i].sigma;
      attr_misfit.dof_real[i] = floored ? 0.0 : real.items[i].sigma_dof;
      attr_misfit.dof_sim[i] = noise.dof[i];
    }
  }
  const double loss_cal0 = loss_over(z0, sy, e0, calib, attr_misfit), loss_cal0R = loss_over(z0R, sy, eR, calib, attr_misfit);
  if (n_cal == 0) throw InputError("no calibration observation could be simulated (all unavailable or withheld)");

  nlohmann::json rep;
  rep["chi2_baseline"] = chi2_all0;
  rep["n_observations"] = n_valid;
  rep["n_calibration"] = n_cal;
  rep["n_withheld"] = n_held;
  rep["withheld"] = wdesc;
  rep["noise_model"] = std::string("sigma_sim = sd / sqrt(replicates of the point); sd: the within-group spread of ") +
                       (opt.noise_from_responses ? "every replicated simulation (the baseline's " +
                                                       std::to_string(opt.baseline_replicates) + " seeds per condition and each effect strength's " +
                                                       std::to_string(opt.replicates) + ")"
                                                 : "the baseline's " + std::to_string(opt.baseline_replicates) + " seeds per condition") +
                       (std::isinf(opt.noise_pool_dof) ? std::string(", variance pooled over the conditions per observable")
                        : opt.noise_pool_dof > 0 ? ", each condition's variance shrunk toward the observable's pool over the conditions (worth " +
                                                       g(opt.noise_pool_dof) + " degrees of freedom)"
                                                 : std::string(", each condition's own variance")) +
                       ", at least " + g(noise_dof_min) + " degrees of freedom per observation";
  rep["noise_degrees_of_freedom_min"] = noise_dof_min;
  rep["real_sampling_floor"] =
      opt.real_sampling_floor ? "sigma_real >= sd / sqrt(n) where the data give their repeats n (" + std::to_string(n_floored) +
                                    " observations raised)"
                              : std::string("off");
  rep["attribution_misfit"] =
      opt.student_t ? std::string("Student's t, (nu + 1) ln(1 + z^2 / nu) with nu the Welch-Satterthwaite degrees of freedom of "
                                  "the real sigma's (sigma_dof) and the simulated sigma's (chi2 fields of attribution and "
                                  "confirmation hold its sum)")
      : hk > 0 ? "Huber, k = " + g(hk) + " (chi2 fields of attribution and confirmation hold its sum)"
               : std::string("chi^2");

  // --- localisation
  std::vector<size_t> order;
  for (size_t i = 0; i < N; ++i)
    if (valid[i]) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return std::abs(z0[a]) > std::abs(z0[b]); });
  nlohmann::json loc = nlohmann::json::array();
  for (size_t i : order) {
    const auto& ob = real.items[i];
    nlohmann::json e = {{"observable", ob.observable}, {"gap_over_D", ob.gap_over_D}, {"speed", ob.speed}};
    if (ob.at_over_D) e["at_over_D"] = *ob.at_over_D;
    e["region"] = find_observable(ob.observable)->region;
    e["real"] = y[i];
    e["sigma"] = sy[i];
    e["sim"] = m0[i];
    e["sim_sigma"] = e0[i];
    e["z"] = z0[i];
    e["withheld"] = static_cast<bool>(W[i]);
    loc.push_back(e);
  }
  rep["localization"] = loc;
  nlohmann::json unavailable = nlohmann::json::array();
  for (size_t i = 0; i < N; ++i)
    if (!valid[i]) unavailable.push_back(real.items[i].key());
  rep["unavailable"] = unavailable;
  auto groups = [&](auto keyf) {
    std::map<std::string, std::pair<double, int>> m;
    for (size_t i = 0; i < N; ++i)
      if (valid[i]) {
        auto& p = m[keyf(i)];
        p.first += z0[i] * z0[i];
        p.second++;
      }
    nlohmann::json a = nlohmann::json::array();
    for (const auto& [k, p] : m)
      a.push_back({{"group", k}, {"n", p.second}, {"chi2", p.first}, {"chi2_per_point", p.first / p.second},
                   {"stands_out", p.first / p.second >= 4.0}});
    std::sort(a.begin(), a.end(), [](const auto& u, const auto& v) { return u["chi2_per_point"] > v["chi2_per_point"]; });
    return a;
  };
  rep["groups"] = {
      {"by_observable", groups([&](size_t i) { return real.items[i].observable; })},
      {"by_condition", groups([&](size_t i) { return real.items[i].condition(); })},
      {"by_region", groups([&](size_t i) { return find_observable(real.items[i].observable)->region; })}};

  // --- attribution
  // How far the data can see: noise alone gives the baseline's calibration chi^2 with
  // probability p; an effect is detectable where its signal reaches detect_s2 (stats.h).
  const double detect_s2 = detectable_signal2(n_cal);
  const double p_noise = chi2_p_value(chi2_cal0, n_cal);
  rep["noise"] = {{"chi2_calibration", chi2_cal0},
                  {"n_calibration", n_cal},
                  {"p_value", p_noise},
                  {"within_noise", p_noise > 0.05},
                  {"detectable_signal2", detect_s2},
                  {"detection_power", 0.8}};
  for (Cand& c : cands) {
    std::vector<double> yy = y, ss = sy;
    for (size_t i = 0; i < N; ++i)
      if (!valid[i]) yy[i] = ss[i] = 1;  // masked out below
    c.fit = fit_strength(c.r, yy, ss, calib, 241, attr_misfit);
    c.bic_v = bic(c.fit.chi2, 1, n_cal);
    c.detect = detection_limits(c.r, c.b, m0, e0, ss, calib, detect_s2);
    std::vector<double> mf, ef;
    c.r.at(c.fit.strength, mf, ef);
    for (size_t i = 0; i < N; ++i)
      if (calib[i]) c.sig.push_back((mf[i] - m0[i]) / std::sqrt(sy[i] * sy[i] + e0[i] * e0[i]));
  }
  std::vector<double> bics{bic(loss_cal0, 0, n_cal)};
  for (const auto& c : cands) bics.push_back(c.bic_v);
  const auto w = bic_weights(bics);
  std::vector<size_t> rank(cands.size());
  for (size_t k = 0; k < rank.size(); ++k) rank[k] = k;
  std::sort(rank.begin(), rank.end(), [&](size_t a, size_t b) { return cands[a].bic_v < cands[b].bic_v; });
  const bool none_best = cands.empty() || bics[0] <= cands[rank[0]].bic_v;
  Diagnosis d;
  const Cand* best = none_best ? nullptr : &cands[rank[0]];
  // Confirmation before blaming an effect: the fit rests on responses of R seeds per strength,
  // whose noise a fit can chase (found: on data made with rolling resistance, fines fitted to
  // chi^2 21.6 against rolling's 27.2, and re-simulated at its fitted strength gave 123, worse
  // than the baseline's 76). So the leading candidates are re-simulated at their fitted
  // strengths in BIC order, and the first whose re-simulated calibration chi^2 still beats the
  // baseline by its BIC penalty is blamed. Costs R x calibration conditions runs per candidate
  // tried (the shrink below reuses them and adds the withheld ones); withheld data take no part
  // in the choice.
  nlohmann::json tried = nlohmann::json::array();
  std::vector<std::pair<const Cand*, double>> confirmed;  // (candidate, re-simulated misfit)
  std::map<const Cand*, std::vector<double>> resim_mean;  // every tried candidate's re-simulated means
  auto resim_loss = [&](const Cand* c) {  // NaN: not confirmed
    for (const auto& [x, c2] : confirmed)
      if (x == c) return c2;
    return kNaN;
  };
  if (opt.confirm_rule != "best" && opt.confirm_rule != "first")
    throw InputError("diagnose: confirm rule '" + opt.confirm_rule + "': expected best or first");
  if (best && opt.resimulate_shrink && opt.confirm_candidates > 0) {
    best = nullptr;
    for (size_t q = 0; q < rank.size() && q < static_cast<size_t>(opt.confirm_candidates); ++q) {
      const Cand& c = cands[rank[q]];
      if (c.bic_v >= bics[0]) break;  // not even its interpolated fit beats the baseline
      std::vector<double> m, unused;
      // calibration conditions only: the choice never looks at withheld data, and a candidate
      // that fails costs no withheld runs (the blamed one's are run by the shrink below)
      sim_stats(real, sim.run(scenes_for(with_effect(base, *c.e, c.fit.strength), opt.replicates, true, kFreshSeeds),
                              "confirm " + c.e->name), m, unused);
      std::vector<double> z(N, kNaN);
      for (size_t i = 0; i < N; ++i)
        if (valid[i] && std::isfinite(m[i])) z[i] = z_score(y[i], sy[i], m[i], eR[i]);
      const double c2 = loss_over(z, sy, eR, calib, attr_misfit);
      resim_mean[&c] = m;
      const bool ok = bic(c2, 1, n_cal) < bic(loss_cal0R, 0, n_cal);
      tried.push_back({{"effect", c.e->name}, {"strength", c.fit.strength}, {"chi2_interpolated", c.fit.chi2},
                       {"chi2_resimulated", c2}, {"confirmed", ok}});
      if (ok) {
        confirmed.push_back({&c, c2});
        if (opt.confirm_rule == "first") break;
      }
    }
    for (const auto& [c, c2] : confirmed)  // in BIC order: a tie of re-simulated misfits keeps the better fit
      if (!best || c2 < resim_loss(best)) best = c;
  }
  // The weights of the re-simulated fits (each candidate tried, and the baseline judged with the
  // same R-seed sigma_sim): what the blame rests on once candidates are re-simulated. The
  // interpolated weights of the attribution table rank the screening only; with "best" the
  // blamed effect can be one the screening ranked second (report.md says so).
  if (!tried.empty()) {
    std::vector<double> rb{bic(loss_cal0R, 0, n_cal)};
    for (const auto& t : tried) rb.push_back(bic(t["chi2_resimulated"].get<double>(), 1, n_cal));
    const auto rw = bic_weights(rb);
    for (size_t q = 0; q < tried.size(); ++q) tried[q]["weight_resimulated"] = rw[q + 1];
    rep["confirmation_baseline"] = {{"chi2", loss_cal0R}, {"weight_resimulated", rw[0]}};
  }
  rep["confirmation"] = tried;
  d.best_effect = best ? best->e->name : "none";
  d.best_strength = best ? best->fit.strength : 0;
  nlohmann::json attr = nlohmann::json::array();
  for (size_t k : rank) {
    const Cand& c = cands[k];
    std::vector<double> mf, ef;
    c.r.at(c.fit.strength, mf, ef);
    // what it explains: the calibration points whose |z| drops most
    std::vector<std::pair<double, size_t>> gain;
    for (size_t i = 0; i < N; ++i)
      if (calib[i]) gain.push_back({std::abs(z0[i]) - std::abs(z_score(y[i], sy[i], mf[i], ef[i])), i});
    std::sort(gain.rbegin(), gain.rend());
    nlohmann::json ex = nlohmann::json::array();
    for (size_t q = 0; q < std::min<size_t>(3, gain.size()); ++q) {
      const size_t i = gain[q].second;
      ex.push_back({{"observation", real.items[i].key()}, {"z_before", z0[i]},
                    {"z_after", z_score(y[i], sy[i], mf[i], ef[i])}});
    }
    nlohmann::json e = {{"effect", c.e->name},
                        {"strength", c.fit.strength},
                        {"strength_ci", {c.fit.lo, c.fit.hi}},
                        {"baseline_strength", c.b},
                        {"at_range_edge", c.fit.at_edge},
                        {"discrete", c.e->discrete},
                        {"simulated_strengths", c.r.strengths},
                        {"chi2", c.fit.chi2},
                        {"bic", c.bic_v},
                        {"weight", w[k + 1]},
                        {"detectable_below", std::isfinite(c.detect.below) ? nlohmann::json(c.detect.below) : nlohmann::json(nullptr)},
                        {"detectable_above", std::isfinite(c.detect.above) ? nlohmann::json(c.detect.above) : nlohmann::json(nullptr)},
                        {"explains", ex}};
    if (best) e["signature_correlation_with_best"] = cosine_similarity(best->sig, c.sig);
    attr.push_back(e);
  }
  attr.push_back({{"effect", "none"}, {"chi2", loss_cal0}, {"bic", bics[0]}, {"weight", w[0]}});
  rep["attribution"] = attr;
  rep["best_effect"] = d.best_effect;
  // Confounded with the blamed effect: a signature alike (correlation above the threshold, and
  // explaining at least half as much), or a fit as good within tie_delta_chi2 (found in the
  // fast-tier self-test: air drag, cohesion and rolling resistance fitted within a few chi^2 of
  // each other, chi^2 21.7 / 23.2 / 24.6, with signatures correlating only 0.69-0.85, so the
  // blame went to whichever the noise favoured). In BIC order.
  nlohmann::json conf = nlohmann::json::array(), conf_why = nlohmann::json::array();
  if (best) {
    auto was_tried = [&](const Cand& c) {
      for (const auto& t : tried)
        if (t["effect"] == c.e->name) return true;
      return false;
    };
    const bool best_resimulated = !confirmed.empty();
    // the variance of a candidate's calibration chi^2 from its response's own noise (tie_sigmas);
    // with a Huber misfit (huber_k) the chi^2 form overstates it for points beyond k
    auto chi2_noise_var = [&](const std::vector<double>& m, const std::vector<double>& e) {
      double v = 0;
      for (size_t i = 0; i < N; ++i)
        if (calib[i] && std::isfinite(m[i])) {
          const double S2 = sy[i] * sy[i] + e[i] * e[i], r = y[i] - m[i];
          v += 4 * r * r * e[i] * e[i] / (S2 * S2);
        }
      return v;
    };
    auto interp_var = [&](const Cand& c) {
      std::vector<double> mf, ef;
      c.r.at(c.fit.strength, mf, ef);
      return chi2_noise_var(mf, ef);
    };
    auto resim_var = [&](const Cand* c) { return chi2_noise_var(resim_mean.at(c), eR); };
    for (size_t k : rank) {
      const Cand& c = cands[k];
      if (&c == best) continue;
      const double r = cosine_similarity(best->sig, c.sig);
      const bool explains_enough = (loss_cal0 - c.fit.chi2) >= 0.5 * (loss_cal0 - best->fit.chi2);
      const bool alike = r > opt.confound_correlation && explains_enough;
      // a tried candidate is compared by its re-simulated misfit (if it was confirmed), one not
      // tried by its interpolated fit; a candidate that failed confirmation is never tied
      bool tied = false;
      double dchi2 = c.fit.chi2 - best->fit.chi2, dchi2_sd = kNaN;
      auto within = [&](double var) {
        dchi2_sd = std::sqrt(var);
        const double tol = std::max(opt.tie_delta_chi2, opt.tie_sigmas > 0 ? opt.tie_sigmas * dchi2_sd : 0.0);
        return tol > 0 && dchi2 <= tol;
      };
      if (was_tried(c)) {
        const double c2 = resim_loss(&c);
        if (best_resimulated && std::isfinite(c2)) {
          dchi2 = c2 - resim_loss(best);
          tied = within(resim_var(&c) + resim_var(best));
        }
      } else {
        tied = within(interp_var(c) + interp_var(*best)) && c.bic_v < bics[0];
      }
      if (!alike && !tied) continue;
      conf.push_back(c.e->name);
      d.confounded_with.push_back(c.e->name);
      conf_why.push_back({{"effect", c.e->name},
                          {"signature_correlation", r},
                          {"delta_chi2", dchi2},
                          {"delta_chi2_sd", std::isfinite(dchi2_sd) ? nlohmann::json(dchi2_sd) : nlohmann::json(nullptr)},
                          {"reason", alike ? (tied ? "alike signature and near-tied fit" : "alike signature") : "near-tied fit"}});
    }
  }
  rep["confounded_with"] = conf;
  rep["confounding"] = conf_why;
  rep["confounding_rule"] = {{"signature_correlation_above", opt.confound_correlation},
                             {"delta_chi2_within", opt.tie_delta_chi2},
                             {"or_within_sd_of_the_difference", opt.tie_sigmas}};
  if (best) {
    rep["best_strength"] = best->fit.strength;
    rep["best_strength_ci"] = {best->fit.lo, best->fit.hi};
  }

  // --- shrink
  nlohmann::json sh;
  std::vector<double> z1(N, kNaN);
  if (best) {
    std::vector<double> m1, e1;
    bool resim = opt.resimulate_shrink;
    if (resim) {
      std::vector<double> unused;
      sim_stats(real, sim.run(scenes_for(with_effect(base, *best->e, best->fit.strength), opt.replicates, false, kFreshSeeds),
                         "shrink"),
                m1, unused);
      e1 = eR;
    } else {
      best->r.at(best->fit.strength, m1, e1);
    }
    for (size_t i = 0; i < N; ++i)
      if (valid[i] && std::isfinite(m1[i])) z1[i] = z_score(y[i], sy[i], m1[i], e1[i]);
    auto part = [&](const std::vector<bool>& use, double before) {
      int n = 0;
      const double after = chi2_over(z1, use, &n);
      nlohmann::json p = {{"chi2_before", before}, {"chi2_after", after}, {"n", n},
                          {"rms_z_before", n ? std::sqrt(before / n) : 0.0}, {"rms_z_after", n ? std::sqrt(after / n) : 0.0}};
      p["fraction"] = before > 0 ? 1.0 - after / before : 0.0;
      return p;
    };
    sh["effect"] = best->e->name;
    sh["strength"] = best->fit.strength;
    sh["resimulated"] = resim;
    // before and after with the same sigma_sim (of R seeds), so the shrink is the model's
    sh["calibration"] = part(calib, resim ? chi2_cal0R : chi2_cal0);
    if (n_held > 0) sh["withheld"] = part(held, resim ? chi2_held0R : chi2_held0);
    else sh["withheld"] = nullptr;
    // predicted by the interpolated response (calibration)
    sh["predicted_calibration_chi2"] = best->fit.chi2;
    nlohmann::json per = nlohmann::json::object();
    for (size_t i = 0; i < N; ++i)
      if (valid[i] && std::isfinite(z1[i])) {
        auto& p = per[real.items[i].observable];
        if (p.is_null()) p = {{"chi2_before", 0.0}, {"chi2_after", 0.0}, {"n", 0}};
        p["chi2_before"] = p.value("chi2_before", 0.0) + z0[i] * z0[i];
        p["chi2_after"] = p.value("chi2_after", 0.0) + z1[i] * z1[i];
        p["n"] = p.value("n", 0) + 1;
      }
    sh["by_observable"] = per;
    // the withheld shrink judged against the withheld data's own noise (stats.h,
    // judge_withheld_shrink): where they show no gap beyond it, the fraction is noise over noise
    const double fc = sh["calibration"]["fraction"];
    bool over = false;
    if (n_held > 0) {
      auto& w = sh["withheld"];
      const ShrinkVerdict v = judge_withheld_shrink(fc, w["chi2_before"], w["chi2_after"], w["n"]);
      w["p_before"] = v.p_before;
      w["p_after"] = v.p_after;
      w["gap_beyond_noise"] = v.gap_beyond_noise;
      over = v.over_fitting;
    }
    sh["over_fitting"] = over;
  } else {
    sh = {{"effect", "none"},
          {"note", tried.empty() ? "no candidate effect lowers the BIC below the baseline's"
                                 : "no candidate's fit was confirmed by re-simulation (see confirmation)"}};
  }
  rep["shrink"] = sh;
  d.report = rep;

  // --- files
  std::vector<std::string> rows, cols;
  for (size_t i = 0; i < N; ++i) {
    const auto& ob = real.items[i];
    const std::string r = ob.observable + (ob.at_over_D ? "@" + g(*ob.at_over_D) : "");
    if (std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
    if (std::find(cols.begin(), cols.end(), ob.condition()) == cols.end()) cols.push_back(ob.condition());
  }
  std::vector<std::vector<double>> cell(rows.size(), std::vector<double>(cols.size(), kNaN));
  for (size_t i = 0; i < N; ++i) {
    const auto& ob = real.items[i];
    const std::string r = ob.observable + (ob.at_over_D ? "@" + g(*ob.at_over_D) : "");
    const size_t ri = std::find(rows.begin(), rows.end(), r) - rows.begin();
    const size_t ci = std::find(cols.begin(), cols.end(), ob.condition()) - cols.begin();
    cell[ri][ci] = z0[i];
  }
  d.files.add("gap_map.png", gap_map_png(rows, cols, cell, "gap map: z = (real - sim) / sigma at the baseline"));
  std::vector<std::string> names;
  std::vector<double> chis;
  for (size_t k : rank) {
    names.push_back(cands[k].e->name);
    chis.push_back(cands[k].fit.chi2);
  }
  names.push_back("none");
  chis.push_back(chi2_cal0);
  d.files.add("attribution.png", bar_chart_png(names, chis, "calibration chi^2 left by each effect (fitted)"));

  // report.md
  std::ostringstream md;
  md << "# Sim-to-real gap diagnosis\n\n";
  md << "Observations: " << (real.description.empty() ? "(no description)" : real.description) << "; " << n_valid
     << " usable points (" << n_cal << " calibration, " << n_held << " withheld: " << wdesc << ")";
  if (!unavailable.empty()) md << "; " << unavailable.size() << " not produced by the simulations";
  md << ".\n\n## 1. Where does the gap lie?\n\nBaseline chi^2 = " << g(chi2_all0) << " over " << n_valid
     << " points (RMS z = " << g(n_valid ? std::sqrt(chi2_all0 / n_valid) : 0) << "). On the " << n_cal
     << " calibration points chi^2 = " << g(chi2_cal0) << ": noise alone gives this much or more with p = " << g(p_noise)
     << (p_noise > 0.05 ? " -- **the model agrees with the data within their noise**" : " -- the model and the data disagree beyond their noise")
     << ".\n\n";
  md << "| observation | real | sim (baseline) | z |\n|---|---|---|---|\n";
  for (size_t q = 0; q < std::min<size_t>(order.size(), 12); ++q) {
    const size_t i = order[q];
    md << "| " << real.items[i].key() << (W[i] ? " (withheld)" : "") << " | " << g(y[i]) << " +- " << g(sy[i]) << " | "
       << g(m0[i]) << " +- " << g(e0[i]) << " | " << g(z0[i]) << " |\n";
  }
  md << "\nGroups whose chi^2 per point stands out (>= 4, RMS z >= 2):\n";
  int nst = 0;
  for (const auto& gname : {"by_observable", "by_condition", "by_region"})
    for (const auto& gr : rep["groups"][gname])
      if (gr["stands_out"]) {
        md << "- " << gname << ": " << gr["group"].get<std::string>() << " (chi^2/point " << g(gr["chi2_per_point"]) << ", n "
           << gr["n"] << ")\n";
        ++nst;
      }
  if (!nst) md << "- none\n";
  md << "\nGap map: `gap_map.png` (rows: observables, columns: conditions; red = real above sim, blue = below).\n";
  md << "\n## 2. Which unmodelled effect causes it?\n\nEach effect's strength fitted to its response interpolated between the simulated "
        "strengths (the screening; the weights are these fits' BIC weights):\n\n"
        "| effect | strength | interval | chi^2 | BIC | weight |\n|---|---|---|---|---|---|\n";
  for (size_t k : rank) {
    const Cand& c = cands[k];
    md << "| " << c.e->name << " | " << g(c.fit.strength) << (c.fit.at_edge ? " (range edge)" : "") << " | [" << g(c.fit.lo)
       << ", " << g(c.fit.hi) << "] | " << g(c.fit.chi2) << " | " << g(c.bic_v) << " | " << g(w[k + 1]) << " |\n";
  }
  md << "| none (baseline) | | | " << g(chi2_cal0) << " | " << g(bics[0]) << " | " << g(w[0]) << " |\n\n";
  // What the data could have seen: an effect weaker than its limit leaves no trace in them.
  md << "Detection limits of these data (80 % power of the BIC test against the baseline: signal sum d^2/sigma^2 >= "
     << g(detect_s2) << " over the calibration points; \"-\" = not reached within the simulated range):\n\n"
        "| effect | baseline | detectable below | detectable above |\n|---|---|---|---|\n";
  auto lim = [&](double v) { return std::isfinite(v) ? g(v) : std::string("-"); };
  for (size_t k : rank)
    md << "| " << cands[k].e->name << " | " << g(cands[k].b) << " | " << lim(cands[k].detect.below) << " | "
       << lim(cands[k].detect.above) << " |\n";
  md << "\n";
  if (!tried.empty()) {
    md << "Confirmation: the leading candidates re-simulated at their fitted strengths (" << opt.replicates
       << " fresh seeds per calibration condition; rule \"" << opt.confirm_rule << "\": "
       << (opt.confirm_rule == "best" ? "the confirmed one with the lowest re-simulated misfit is blamed"
                                      : "the first confirmed in the order above is blamed")
       << "; the weights from the re-simulated fits, the baseline judged with the same sigma_sim):\n\n"
          "| effect | strength | chi^2 interpolated | chi^2 re-simulated | confirmed | weight |\n|---|---|---|---|---|---|\n";
    for (const auto& t : tried)
      md << "| " << t["effect"].get<std::string>() << " | " << g(t["strength"].get<double>()) << " | "
         << g(t["chi2_interpolated"].get<double>()) << " | " << g(t["chi2_resimulated"].get<double>()) << " | "
         << (t["confirmed"].get<bool>() ? "yes" : "no") << " | " << g(t["weight_resimulated"].get<double>()) << " |\n";
    md << "| none (baseline) | | | " << g(loss_cal0R) << " | | "
       << g(rep["confirmation_baseline"]["weight_resimulated"].get<double>()) << " |\n\n";
  }
  md << "Best: **" << d.best_effect << "**";
  if (best) md << " at strength " << g(best->fit.strength) << " (" << best->e->strength_doc << ")";
  if (!conf.empty()) {
    md << "; not distinguished from (signature correlation > " << g(opt.confound_correlation)
       << ", or a fit within delta chi^2 = " << g(opt.tie_delta_chi2)
       << (opt.tie_sigmas > 0 ? " or " + g(opt.tie_sigmas) + " sd of the difference's own noise" : std::string()) << "):";
    for (const auto& c : conf_why)
      md << " " << c["effect"].get<std::string>() << " (" << c["reason"].get<std::string>() << ", delta chi^2 "
         << g(c["delta_chi2"].get<double>())
         << (c["delta_chi2_sd"].is_number() ? " (its sd " + g(c["delta_chi2_sd"].get<double>()) + ")" : std::string())
         << ", correlation " << g(c["signature_correlation"].get<double>()) << ")";
    md << " -- the data cannot tell these apart; measurements that separate them are needed before one is blamed";
  }
  md << ".\n\n## 3. How far does the gap shrink?\n\n";
  if (best) {
    md << "| data | chi^2 before | chi^2 after | RMS z before | RMS z after | shrink |\n|---|---|---|---|---|---|\n";
    for (const char* part : {"calibration", "withheld"})
      if (!sh[part].is_null())
        md << "| " << part << " | " << g(sh[part]["chi2_before"]) << " | " << g(sh[part]["chi2_after"]) << " | "
           << g(sh[part]["rms_z_before"]) << " | " << g(sh[part]["rms_z_after"]) << " | "
           << g(100.0 * sh[part]["fraction"].get<double>()) << " % |\n";
    md << "\n" << (sh["resimulated"] ? "Re-simulated" : "From the interpolated response") << " at the fitted strength.";
    const bool held_gap = !sh["withheld"].is_null() && sh["withheld"]["gap_beyond_noise"].get<bool>();
    if (!sh["withheld"].is_null() && !held_gap)
      md << " The withheld data show no gap beyond their noise (chi^2 before " << g(sh["withheld"]["chi2_before"])
         << " over " << sh["withheld"]["n"].get<int>() << " points, p = " << g(sh["withheld"]["p_before"])
         << "): their shrink fraction is noise over noise and says nothing about the fit; what they do test is that the "
            "fit opens no gap there (after: p = "
         << g(sh["withheld"]["p_after"]) << ").";
    if (sh["over_fitting"])
      md << (held_gap ? " **Over-fitting**: the withheld gap shrinks far less than the calibration gap."
                      : " **Over-fitting**: the fit opens a gap beyond noise in withheld data that showed none.");
    md << "\n";
  } else {
    md << (tried.empty() ? "No candidate lowers the BIC below the baseline: the gap is not explained by the candidates tried.\n"
                         : "No candidate's fit held when re-simulated at its fitted strength (see `confirmation` in "
                           "gap_report.json): the gap is not explained by the candidates tried.\n");
    if (p_noise > 0.05)
      md << "\nThe data agree with the model within their noise (p = " << g(p_noise)
         << "): there is no gap to explain. An effect weaker than its detection limit above cannot be seen in these "
            "data; more repeats or more conditions lower the limits.\n";
  }
  d.markdown = md.str();
  d.files.add("gap_report.json", rep.dump(2) + "\n");
  d.files.add("report.md", d.markdown);
  return d;
}

}  // namespace spreadlab::gap
