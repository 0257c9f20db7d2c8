#include "engine/analysis/validation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "engine/analysis/cross_run.h"
#include "engine/analysis/csv.h"
#include "engine/analysis/figures.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {

using nlohmann::json;

// Tolerances of the verdicts. Each is written into the report beside the check it decides, so
// a reader can disagree with the number rather than with hidden code.
struct Tolerances {
  double ux_at_gap_abs = 0.10;         // F1: |u_x/U(H = delta) - paper| (about 12 % of 0.86)
  double plateau_slope_max = 0.10;     // F2: slope above H1 in U/D, a quarter of the band's 0.4 U/D
  double ux_half_D_abs = 0.10;         // F3: |u_x/U(H = 0.5 D) - paper| ("approaches 10 %")
  double band_width_abs = 1.0;         // F3: |band width - paper| in D (the A1 bins are D high)
  double band_top_fraction = 0.95;     // F3: the band ends where u_x reaches 95 % of the plateau
  double band_gradient_abs = 0.10;     // F4: |gradient - paper| in U/D (25 %)
  double narrow_gap_below = 2.5;       // F4, F15: the paper's "delta < 2.5 D"
  double l_max_abs = 2.0;              // F5: |l/D at max - paper|: one 2 D bin
  double under_from = -4.0;            // F5: "under the blade": bins with l/D in (-4, 0), the
                                       //     default blade thickness of 4 D (assumed by the paper)
  double gradient_l1_abs = 0.05;       // F5: |du/dl at l = 1 D - paper| in U/D (50 %: one-bin slope)
  double far_over_max = 0.8;           // F5: "decrease": farthest bin below 80 % of the maximum
  double r2_pass = 0.95, r2_partial = 0.80;          // F6: linear fit quality
  double delta_c_pass = 0.25, delta_c_partial = 0.5;  // F7: |delta_c/D - paper|
  double sharp_ratio = 0.5;            // "falls sharply": largest-gap value <= half the smallest's
  double long_patch_over_D = 2.0;      // F8: "none longer than 2 D"
  double longest_rel = 0.30;           // F9: longest patch within 30 % (an extreme value)
  double range_widen = 1.0;            // F9, F10: the paper's range widened by 1 D on each side
  double short_patch_over_D = 3.0;     // F11: short = 1 or 2 legends
  double short_share_min = 0.5;        // F11: at least half the patches are short
  int min_patches = 3;                 // F11: fewer patches say nothing about a distribution
  int min_fit_bins = 3;                // F12: an exponential fitted to at least 3 bins
  double longest_jam_abs = 0.2;        // F12: |longest dt_j/t0 - paper| (bins are 0.05 t0)
  int many_bursts = 3;                 // F14: "many" negative peaks
  double enriched = 1.05, depleted = 0.95;  // F15: volume-fraction ratio of the largest class
  int trend_min_gaps = 3;              // a trend from two gaps is only partial evidence
};
const Tolerances kTol;

constexpr double kGapEps = 1e-6;
bool same_gap(double a, double b) { return std::fabs(a - b) < kGapEps; }

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
std::string gap_str(double g) { return fmt(g, 4) + " D"; }
std::string gap_file(double g) { return "gap" + fmt(g, 4); }

std::string state_hash_of(const ValidationRun& r) {
  return r.run.is_object() && r.run.contains("state_hash") && r.run["state_hash"].is_string() ? r.run["state_hash"].get<std::string>() : "";
}

// ---------------------------------------------------------------------------------------------
// Reading the summaries: a missing key is "not measured"; a key of the wrong type is bad input.

const json* find_path(const json& j, const std::string& path) {
  const json* cur = &j;
  size_t from = 0;
  while (true) {
    const size_t dot = path.find('.', from);
    const std::string key = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  return cur->is_null() ? nullptr : cur;
}

std::optional<double> opt_num(const json& j, const std::string& path, const std::string& name) {
  const json* v = find_path(j, path);
  if (!v) return std::nullopt;
  if (!v->is_number()) throw InputError(name + ": key '" + path + "' must be a number");
  return v->get<double>();
}

std::vector<double> num_array(const json& j, const std::string& key, const std::string& name) {
  if (!j.contains(key) || !j[key].is_array()) throw InputError(name + ": key '" + key + "' must be an array of numbers");
  std::vector<double> v;
  for (const auto& e : j[key]) {
    if (!e.is_number()) throw InputError(name + ": key '" + key + "' must be an array of numbers");
    v.push_back(e.get<double>());
  }
  return v;
}

struct Curve {
  std::vector<double> x, y;  // bins with samples only
};

std::optional<Curve> opt_profile(const json& s, const std::string& key, const std::string& name) {
  const json* p = find_path(s, key + ".profile");
  if (!p) return std::nullopt;
  const std::string where = name + ": " + key + ".profile";
  const auto pos = num_array(*p, "pos_over_D", where), ux = num_array(*p, "ux_over_U", where);
  const auto n = num_array(*p, "samples", where);
  if (pos.size() != ux.size() || pos.size() != n.size())
    throw InputError(where + ": pos_over_D, ux_over_U and samples differ in length");
  Curve c;
  for (size_t i = 0; i < pos.size(); ++i)
    if (n[i] > 0) c.x.push_back(pos[i]), c.y.push_back(ux[i]);
  return c;
}

std::optional<double> ols_slope(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size(), my /= y.size();
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  if (sxx <= 0) return std::nullopt;
  return sxy / sxx;
}

// The height where the curve first reaches `level` going up from below, linearly interpolated.
std::optional<double> first_reach(const Curve& c, double level) {
  for (size_t i = 0; i < c.x.size(); ++i)
    if (c.y[i] >= level) {
      if (i == 0) return c.x[0];
      const double f = (level - c.y[i - 1]) / (c.y[i] - c.y[i - 1]);
      return c.x[i - 1] + f * (c.x[i] - c.x[i - 1]);
    }
  return std::nullopt;
}

// A1 quantities the run summary does not hold, from its profile.
void a1_derived(const Curve& c, double gap, std::optional<double> plateau, std::map<std::string, double>& v) {
  Curve above;
  for (size_t i = 0; i < c.x.size(); ++i)
    if (c.x[i] >= gap + 1.0 - kGapEps) above.x.push_back(c.x[i]), above.y.push_back(c.y[i]);
  if (auto s = ols_slope(above.x, above.y)) v["a1.slope_above_H1"] = *s;
  if (!plateau || c.x.empty()) return;
  // The band's lower edge: where u_x/U rises through 0.1 (the paper's boundary); at the base when
  // even the lowest bin moves faster.
  double lo = 0;
  if (c.y[0] < 0.1) {
    auto r = first_reach(c, 0.1);
    if (!r) return;
    lo = *r;
  }
  if (auto hi = first_reach(c, kTol.band_top_fraction * *plateau)) v["a1.band_width"] = *hi - lo;
}

// A2 shape measures: the smallest u_x under the blade, the margin by which the steepest rise is
// the one across the tip, and the farthest bin over the maximum.
void a2_derived(const Curve& c, std::map<std::string, double>& v) {
  std::optional<double> under;
  for (size_t i = 0; i < c.x.size(); ++i)
    if (c.x[i] > kTol.under_from && c.x[i] < 0) under = std::min(under.value_or(c.y[i]), c.y[i]);
  if (under) v["a2.min_under"] = *under;
  std::optional<double> tip, other;
  for (size_t i = 0; i + 1 < c.x.size(); ++i) {
    const double s = (c.y[i + 1] - c.y[i]) / (c.x[i + 1] - c.x[i]);
    auto& slot = (c.x[i] < 1.0 && c.x[i + 1] > -1.0) ? tip : other;  // the interval meets (-1, 1)
    slot = std::max(slot.value_or(s), s);
  }
  if (tip && other) v["a2.tip_rise_margin"] = *tip - *other;
  if (!c.y.empty()) {
    const double mx = *std::max_element(c.y.begin(), c.y.end());
    if (mx > 0) v["a2.far_over_max"] = c.y.back() / mx;
  }
}

// The class of the largest clumps (largest volume per clump in the initial heap) and the
// volume-fraction ratios of that class.
void a8_derived(const json& seg, const std::string& name, std::map<std::string, double>& v) {
  const json* classes = find_path(seg, "heap_initial.classes");
  if (!classes || !classes->is_object()) return;
  std::string large;
  double best = -1;
  for (const auto& [k, c] : classes->items()) {
    const auto n = opt_num(c, "n", name), vol = opt_num(c, "volume_m3", name);
    if (n && vol && *n > 0 && *vol / *n > best) best = *vol / *n, large = k;
  }
  if (large.empty()) return;
  v["a8.large_class"] = std::strtod(large.c_str(), nullptr);
  for (const auto& [key, out] : {std::pair{"volume_fraction_ratio_heap_over_heap_initial", "a8.heap_ratio_large"},
                                 std::pair{"volume_fraction_ratio_layer_over_heap_initial", "a8.layer_ratio_large"}}) {
    const json* r = find_path(seg, key);
    if (r && r->is_object() && r->contains(large)) {
      if (!(*r)[large].is_number()) throw InputError(name + ": key 'A8_segregation." + std::string(key) + "' must hold numbers");
      v[out] = (*r)[large].get<double>();
    }
  }
}

// Everything the findings use from one run: scalars by key, plus the patch data pooled over seeds.
struct RunData {
  std::string dir;
  double gap = 0;
  std::optional<double> seed;
  std::map<std::string, double> v;
  std::map<double, double> freq_by_length;  // A5 Hz by length/D (present when A4 is)
  std::vector<double> patch_lengths;
  bool has_patches = false;
  double area_m2 = 0;  // analysed layer area (0: unknown)
};

void read_patches(const json& pj, const std::string& name, RunData& d) {
  d.has_patches = true;
  const std::string k = "A4_A5_A9_patches";
  const auto n = opt_num(pj, "n_patches", name + ": " + k);
  const auto from = opt_num(pj, "window.x_from_over_D", name + ": " + k);
  const auto to = opt_num(pj, "window.x_to_over_D", name + ": " + k);
  if (n) d.v["a4.patches_per_100D"] = (from && to && *to > *from) ? *n * 100.0 / (*to - *from) : *n;
  if (n && *n > 0) {
    if (auto m = opt_num(pj, "mean_length_over_D", name)) d.v["a5.mean_length"] = *m;
    if (auto l = opt_num(pj, "longest_over_D", name)) d.v["a5.longest"] = *l;
  }
  if (const json* f = find_path(pj, "frequency_hz_by_length"); f && f->is_object())
    for (const auto& [len, hz] : f->items()) {
      if (!hz.is_number()) throw InputError(name + ": key '" + k + ".frequency_hz_by_length' must hold numbers");
      d.freq_by_length[std::strtod(len.c_str(), nullptr)] = hz.get<double>();
    }
  int longer = 0;
  double longest = -1;
  if (const json* ps = find_path(pj, "patches"); ps && ps->is_array())
    for (const auto& p : *ps) {
      const auto len = opt_num(p, "length_over_D", name + ": " + k + ".patches");
      if (!len) continue;
      d.patch_lengths.push_back(*len);
      if (*len > kTol.long_patch_over_D + kGapEps) ++longer;
      if (*len > longest) {
        longest = *len;
        if (auto x = opt_num(p, "x_start_over_D", name)) d.v["a5.longest_x"] = *x;
      }
    }
  d.v["a4.long_patches"] = longer;
  const auto w = opt_num(pj, "width_over_D", name), D = opt_num(pj, "D", name);
  if (from && to && w && D) d.area_m2 = (*to - *from) * *w * *D * *D;
}

void read_jams(const json& jj, const std::string& name, RunData& d) {
  const std::string k = name + ": A6_jams";
  if (auto m = opt_num(jj, "max_duration_over_t0", k)) d.v["a6.max_duration"] = *m;
  if (auto n = opt_num(jj, "n_jams", k)) d.v["a6.n_jams"] = *n;
  const json* fit = find_path(jj, "exp_fit");
  const auto tau = fit ? opt_num(*fit, "tau_over_t0", k) : std::nullopt;
  const auto bins = fit ? opt_num(*fit, "bins_fitted", k) : std::nullopt;
  if (tau) d.v["a6.tau"] = *tau;
  d.v["a6.exp_decay"] = (tau && *tau > 0 && bins && *bins >= kTol.min_fit_bins) ? 1.0 : 0.0;
  auto bin_hz = [&](const json* h, std::optional<double> at) -> std::optional<double> {
    if (!h || !h->is_array() || h->empty()) return std::nullopt;
    for (const auto& b : *h) {
      const auto lo = opt_num(b, "lo_over_t0", k), hi = opt_num(b, "hi_over_t0", k), hz = opt_num(b, "hz", k);
      if (!lo || !hi || !hz) continue;
      if (!at || (*at >= *lo && *at < *hi)) return hz;
    }
    return std::nullopt;
  };
  const json* h = find_path(jj, "frequency_hz_by_duration");
  if (auto s = bin_hz(h, std::nullopt)) d.v["a6.short_hz"] = *s;
  if (auto s = bin_hz(find_path(jj, "poisson_baseline.frequency_hz_by_duration"), std::nullopt))
    d.v["a6.short_baseline_hz"] = *s;
  if (d.v.count("a6.max_duration"))
    if (auto s = bin_hz(h, d.v["a6.max_duration"])) d.v["a6.longest_hz"] = *s;
}

RunData run_data(const ValidationRun& r) {
  const std::string& name = r.analysis_name;
  const json& s = r.analysis;
  if (!s.is_object()) throw InputError(name + ": not a JSON object");
  RunData d;
  d.dir = r.dir;
  const auto gap = opt_num(s, "gap_over_D", name);
  if (!gap) throw InputError(name + ": missing key 'gap_over_D'");
  d.gap = *gap;
  if (r.run.is_object()) d.seed = opt_num(r.run, "seed", r.dir + "/summary.json");
  auto take = [&](const std::string& path, const std::string& key) {
    if (auto x = opt_num(s, path, name)) d.v[key] = *x;
  };
  take("A1_before_blade.ux_over_U_at_H_eq_gap", "a1.at_gap");
  take("A1_before_blade.ux_over_U_at_H_0p5D", "a1.at_half_D");
  take("A1_before_blade.plateau_ux_over_U", "a1.plateau");
  take("A1_before_blade.band_gradient_U_per_D", "a1.band_gradient");
  if (auto c = opt_profile(s, "A1_before_blade", name)) {
    std::optional<double> plateau;
    if (d.v.count("a1.plateau")) plateau = d.v["a1.plateau"];
    a1_derived(*c, d.gap, plateau, d.v);
  }
  take("A2_under_blade.l_over_D_at_max", "a2.l_at_max");
  take("A2_under_blade.ux_over_U_max", "a2.max");
  take("A2_under_blade.gradient_at_l_1D_U_per_D", "a2.gradient_l1");
  if (auto c = opt_profile(s, "A2_under_blade", name)) a2_derived(*c, d.v);
  take("A3_deposit.deposited_volume_m3", "a3.volume");
  if (const json* pj = find_path(s, "A4_A5_A9_patches")) read_patches(*pj, name, d);
  if (const json* jj = find_path(s, "A6_jams")) read_jams(*jj, name, d);
  take("A7_bursts.n_peaks", "a7.n_peaks");
  take("A7_bursts.rate_hz", "a7.rate_hz");
  take("A7_bursts.backward.n_peaks", "a7.back_n_peaks");
  take("A7_bursts.backward.min_px", "a7.back_min_px");
  take("A7_bursts.backward.ux_min_over_U", "a7.back_ux_min");
  if (const json* seg = find_path(s, "A8_segregation")) a8_derived(*seg, name, d.v);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Findings file.

struct Rule {
  const char* analysis;
  std::vector<const char*> numbers;  // reference values the rule needs
  std::vector<const char*> ranges;   // [lo, hi] reference values
};

const std::map<int, Rule>& rules() {
  static const std::map<int, Rule> r = {
      {1, {"A1", {"value"}, {}}},
      {2, {"A1", {}, {}}},
      {3, {"A1", {"value", "band_over_D"}, {}}},
      {4, {"A1", {"value_U_per_D"}, {}}},
      {5, {"A2", {"max_at_l_over_D", "gradient_U_per_D"}, {}}},
      {6, {"A3", {}, {}}},
      {7, {"A3", {"delta_c_over_D"}, {}}},
      {8, {"A4", {}, {}}},
      {9, {"A5", {"longest_over_D"}, {"mean_over_D"}}},
      {10, {"A5", {}, {"longest_over_D"}}},
      {11, {"A5", {}, {}}},
      {12, {"A6", {"longest_over_t0", "longest_hz"}, {}}},
      {13, {"A6", {}, {}}},
      {14, {"A7", {}, {}}},
      {15, {"A8", {}, {}}},
  };
  return r;
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

struct Ctx {
  std::vector<RunData> runs;  // sorted by gap, seed, dir
  std::vector<double> gaps, paper_gaps;

  Quantity quantity(const std::string& key, const std::string& name, const std::string& unit) const {
    Quantity q{name, unit, {}};
    for (const auto& r : runs) {
      auto it = r.v.find(key);
      if (it == r.v.end()) continue;
      if (q.by_gap.empty() || !same_gap(q.by_gap.back().gap_over_D, r.gap)) q.by_gap.push_back({r.gap, {}, {}, {}});
      q.by_gap.back().values.push_back(it->second);
      q.by_gap.back().runs.push_back(r.dir);
    }
    for (auto& g : q.by_gap) g.stat = stat_of(g.values);
    return q;
  }
  // The paper's gaps and the gaps run that satisfy keep, increasing, without repeats.
  std::vector<double> gaps_to_check(const std::function<bool(double)>& keep) const {
    std::vector<double> g;
    for (double x : paper_gaps) if (keep(x)) g.push_back(x);
    for (double x : gaps) if (keep(x)) g.push_back(x);
    std::sort(g.begin(), g.end());
    g.erase(std::unique(g.begin(), g.end(), same_gap), g.end());
    return g;
  }
  bool ran(double gap) const {
    return std::any_of(gaps.begin(), gaps.end(), [&](double g) { return same_gap(g, gap); });
  }
  // The per-gap figure FILE (a run's analysis/FILE) as named in the figure folder: the archived
  // copy of the first run at the gap that has it, else a name that the report marks missing.
  std::vector<FigureCopy> copies;
  std::vector<double> copy_gaps;  // the gap of each copy
  std::string fig(const std::string& file, const std::string& prefix, double gap) const {
    for (size_t i = 0; i < copies.size(); ++i)
      if (same_gap(copy_gaps[i], gap) && copies[i].name.size() >= file.size() &&
          copies[i].name.compare(copies[i].name.size() - file.size(), file.size(), file) == 0)
        return copies[i].name;
    return prefix + gap_file(gap) + ".png";
  }
};

std::string stat_str(const Stat& s) {
  if (s.n == 1) return fmt(s.mean);
  return fmt(s.mean) + " ± " + fmt(s.sd, 2) + " [" + fmt(s.min) + ", " + fmt(s.max) + "] (n = " + std::to_string(s.n) + ")";
}

Check not_measured(std::string what, std::string why) {
  return {std::move(what), CheckStatus::not_measured, std::move(why)};
}

// One check per gap: pred(mean) decides pass or fail; a gap with no value is not measured.
void per_gap_checks(const Quantity& q, const std::vector<double>& gaps, const std::string& what,
                    const std::function<CheckStatus(double)>& pred, std::vector<Check>& out) {
  for (double g : gaps) {
    const std::string w = "at " + gap_str(g) + ": " + what;
    if (const GapValues* v = q.at(g))
      out.push_back({w, pred(v->stat.mean), q.name + " = " + stat_str(v->stat)});
    else
      out.push_back(not_measured(w, "no run at this gap has " + q.name));
  }
}

CheckStatus within(double v, double ref, double tol) { return std::fabs(v - ref) <= tol ? CheckStatus::pass : CheckStatus::fail; }
CheckStatus in_range(double v, double lo, double hi) { return (v >= lo && v <= hi) ? CheckStatus::pass : CheckStatus::fail; }

// Decrease with the gap, on the per-gap means: pass when the means never rise from one gap to
// the next, the largest gap is below the smallest (at most sharp_ratio times it when given), and
// at least trend_min_gaps gaps were run; partial when the largest gap is below the smallest but
// one of those fails; fail when it is not below.
Check decrease_check(const Quantity& q, const std::string& what, std::optional<double> sharp_ratio) {
  Check c{what, CheckStatus::not_measured, ""};
  if (q.by_gap.size() < 2) {
    c.detail = q.name + " at " + std::to_string(q.by_gap.size()) + " gap(s): a trend needs at least 2";
    return c;
  }
  bool monotone = true;
  std::string series;
  for (size_t i = 0; i < q.by_gap.size(); ++i) {
    if (i > 0 && q.by_gap[i].stat.mean > q.by_gap[i - 1].stat.mean) monotone = false;
    series += (i ? ", " : "") + gap_str(q.by_gap[i].gap_over_D) + ": " + fmt(q.by_gap[i].stat.mean);
  }
  const double first = q.by_gap.front().stat.mean, last = q.by_gap.back().stat.mean;
  const bool lower = last < first;
  const bool sharp = !sharp_ratio || last <= *sharp_ratio * first;
  const bool enough = static_cast<int>(q.by_gap.size()) >= kTol.trend_min_gaps;
  c.status = !lower ? CheckStatus::fail : (monotone && sharp && enough) ? CheckStatus::pass : CheckStatus::partial;
  c.detail = q.name + " (means): " + series;
  if (lower && !monotone) c.detail += "; not monotone";
  if (lower && !sharp) c.detail += "; not sharp (largest gap > " + fmt(*sharp_ratio) + " x smallest)";
  if (lower && !enough) c.detail += "; only " + std::to_string(q.by_gap.size()) + " gaps";
  return c;
}

double num_of(const json& f, const char* key) { return f.at(key).get<double>(); }
std::pair<double, double> range_of(const json& f, const char* key) { return {f.at(key)[0].get<double>(), f.at(key)[1].get<double>()}; }

const std::string kFig09 = "fig09_before_blade_by_gap.png", kFig10 = "fig10_under_blade_by_gap.png",
                  kFig12 = "fig12_deposit_vs_gap.png", kFig13 = "fig13_legends_by_gap.png",
                  kFig14 = "fig14_patch_frequency_by_gap.png", kFig15 = "fig15_patch_probability_by_gap.png",
                  kFig16 = "fig16_jams_by_gap.png";

void f1(const Ctx& c, const json& f, FindingResult& r) {
  const double ref = num_of(f, "value");
  const Quantity q = c.quantity("a1.at_gap", "u_x/U at H = δ", "U");
  r.paper = "u_x/U(H = δ) ≈ " + fmt(ref) + " at every gap";
  r.criterion = "at every gap (the paper's and those run): |u_x/U(H = δ) - " + fmt(ref) + "| <= " + fmt(kTol.ux_at_gap_abs);
  per_gap_checks(q, c.gaps_to_check([](double) { return true; }), "|u_x/U - " + fmt(ref) + "| <= " + fmt(kTol.ux_at_gap_abs),
                 [&](double v) { return within(v, ref, kTol.ux_at_gap_abs); }, r.checks);
  r.quantities = {q};
  r.figures = {kFig09};
}

void f2(const Ctx& c, const json&, FindingResult& r) {
  const Quantity q = c.quantity("a1.slope_above_H1", "slope of u_x/U above H1 = δ + D", "U/D");
  const Quantity band = c.quantity("a1.band_gradient", "band gradient (H <= δ)", "U/D");
  r.paper = "u_x/U rises with H and is flat above H1 = δ + D";
  r.criterion = "at every gap: least-squares slope of u_x/U over the A1 bins with H >= δ + D is <= " +
                fmt(kTol.plateau_slope_max) + " U/D (a quarter of the paper's band gradient)";
  per_gap_checks(q, c.gaps_to_check([](double) { return true; }), "slope above H1 <= " + fmt(kTol.plateau_slope_max) + " U/D",
                 [](double v) { return v <= kTol.plateau_slope_max ? CheckStatus::pass : CheckStatus::fail; }, r.checks);
  r.quantities = {q, band, c.quantity("a1.plateau", "plateau u_x/U", "U")};
  r.figures = {kFig09};
}

void f3(const Ctx& c, const json& f, FindingResult& r) {
  const double ref = num_of(f, "value"), band_ref = num_of(f, "band_over_D"), g = 3.0;
  const Quantity q = c.quantity("a1.at_half_D", "u_x/U at H = 0.5 D", "U");
  const Quantity b = c.quantity("a1.band_width", "shear band width", "D");
  r.paper = "at δ = 3.0 D: u_x/U(H = 0.5 D) ≈ " + fmt(ref) + ", shear band ≈ " + fmt(band_ref) + " D";
  r.criterion = "at 3 D: |u_x/U(0.5 D) - " + fmt(ref) + "| <= " + fmt(kTol.ux_half_D_abs) +
                "; band width (from where u_x/U rises through 0.1, or the base, up to " +
                fmt(kTol.band_top_fraction) + " x plateau) within " + fmt(kTol.band_width_abs) + " D of " + fmt(band_ref) + " D";
  per_gap_checks(q, {g}, "|u_x/U(0.5 D) - " + fmt(ref) + "| <= " + fmt(kTol.ux_half_D_abs),
                 [&](double v) { return within(v, ref, kTol.ux_half_D_abs); }, r.checks);
  per_gap_checks(b, {g}, "|band width - " + fmt(band_ref) + " D| <= " + fmt(kTol.band_width_abs) + " D",
                 [&](double v) { return within(v, band_ref, kTol.band_width_abs); }, r.checks);
  r.quantities = {q, b};
  r.figures = {kFig09};
}

void f4(const Ctx& c, const json& f, FindingResult& r) {
  const double ref = num_of(f, "value_U_per_D");
  const Quantity q = c.quantity("a1.band_gradient", "band gradient (slope over H <= δ)", "U/D");
  r.paper = "gradient ≈ " + fmt(ref) + " U/D for δ < " + fmt(kTol.narrow_gap_below) + " D, independent of the gap";
  r.criterion = "at every gap < " + fmt(kTol.narrow_gap_below) + " D: |gradient - " + fmt(ref) + "| <= " + fmt(kTol.band_gradient_abs) +
                " U/D (so also within " + fmt(2 * kTol.band_gradient_abs) + " U/D of each other)";
  per_gap_checks(q, c.gaps_to_check([](double g) { return g < kTol.narrow_gap_below - kGapEps; }),
                 "|gradient - " + fmt(ref) + "| <= " + fmt(kTol.band_gradient_abs) + " U/D",
                 [&](double v) { return within(v, ref, kTol.band_gradient_abs); }, r.checks);
  r.quantities = {q};
  r.figures = {kFig09};
}

void f5(const Ctx& c, const json& f, FindingResult& r) {
  const double lref = num_of(f, "max_at_l_over_D"), gref = num_of(f, "gradient_U_per_D");
  const Quantity under = c.quantity("a2.min_under", "smallest u_x/U for l/D in (" + fmt(kTol.under_from) + ", 0)", "U");
  const Quantity tip = c.quantity("a2.tip_rise_margin", "steepest rise across the tip minus steepest elsewhere", "U/D");
  const Quantity lmax = c.quantity("a2.l_at_max", "l/D at the maximum", "D");
  const Quantity grad = c.quantity("a2.gradient_l1", "du_x/dl at l = 1 D", "U/D");
  const Quantity fall = c.quantity("a2.far_over_max", "farthest bin over the maximum", "");
  const double largest = c.paper_gaps.empty() ? 1e300 : *std::max_element(c.paper_gaps.begin(), c.paper_gaps.end());
  r.paper = "u_x > 0 under the blade; sharp rise for l/D in [-1, 1]; maximum near l/D = " + fmt(lref) +
            "; then a decrease to a plateau (not at the largest gap); gradient at l = 1 D ≈ " + fmt(gref) + " U/D";
  r.criterion = "at every gap: u_x/U > 0 in the bins with l/D in (" + fmt(kTol.under_from) +
                ", 0); the steepest rise between adjacent bins is across l/D in (-1, 1); |l/D at max - " + fmt(lref) + "| <= " +
                fmt(kTol.l_max_abs) + " (one bin); |gradient at l = 1 D - " + fmt(gref) + "| <= " + fmt(kTol.gradient_l1_abs) +
                " U/D; below the largest paper gap (" + gap_str(largest) + "): farthest bin <= " + fmt(kTol.far_over_max) + " x maximum";
  const auto all = c.gaps_to_check([](double) { return true; });
  auto pos = [](double v) { return v > 0 ? CheckStatus::pass : CheckStatus::fail; };
  per_gap_checks(under, all, "u_x/U > 0 under the blade", pos, r.checks);
  per_gap_checks(tip, all, "steepest rise across the tip", pos, r.checks);
  per_gap_checks(lmax, all, "|l/D at max - " + fmt(lref) + "| <= " + fmt(kTol.l_max_abs),
                 [&](double v) { return within(v, lref, kTol.l_max_abs); }, r.checks);
  per_gap_checks(grad, all, "|gradient at l = 1 D - " + fmt(gref) + "| <= " + fmt(kTol.gradient_l1_abs),
                 [&](double v) { return within(v, gref, kTol.gradient_l1_abs); }, r.checks);
  per_gap_checks(fall, c.gaps_to_check([&](double g) { return g < largest - kGapEps; }),
                 "decrease after the maximum (farthest <= " + fmt(kTol.far_over_max) + " x max)",
                 [](double v) { return v <= kTol.far_over_max ? CheckStatus::pass : CheckStatus::fail; }, r.checks);
  r.quantities = {under, tip, lmax, grad, fall, c.quantity("a2.max", "maximum u_x/U", "U")};
  r.figures = {kFig10};
}

// A3: V_pt per gap (scaled to the largest analysed area when the runs' areas differ), fitted on
// the per-gap means so that the seeds at a gap weigh as one point.
Quantity deposit_quantity(const Ctx& c, std::vector<std::string>* warnings) {
  double ref_area = 0;
  bool differ = false;
  for (const auto& r : c.runs)
    if (r.v.count("a3.volume") && r.area_m2 > 0) {
      if (ref_area > 0 && std::fabs(r.area_m2 - ref_area) > 1e-6 * std::max(ref_area, r.area_m2)) differ = true;
      ref_area = std::max(ref_area, r.area_m2);
    }
  Ctx scaled = c;
  if (differ) {
    for (auto& r : scaled.runs)
      if (r.v.count("a3.volume")) {
        if (r.area_m2 > 0) r.v["a3.volume"] *= ref_area / r.area_m2;
        else r.v.erase("a3.volume");  // cannot be put on the same footing
      }
    if (warnings) warnings->push_back("warning: A3: the runs' analysed areas differ; V_pt scaled to " + fmt(ref_area, 4) + " m^2");
  }
  return scaled.quantity("a3.volume", differ ? "V_pt (scaled to one analysed area)" : "V_pt", "m^3");
}

std::optional<DepositFit> fit_means(const Quantity& q) {
  std::vector<double> g, v;
  for (const auto& x : q.by_gap) g.push_back(x.gap_over_D), v.push_back(x.stat.mean);
  try {
    return fit_deposit(g, v);
  } catch (const InputError&) {
    return std::nullopt;  // fewer than two gaps or no slope: the checks say "not measured"/"fail"
  }
}

void f6(const Quantity& q, const std::optional<DepositFit>& fit, FindingResult& r) {
  r.paper = "V_pt increases linearly with the gap";
  r.criterion = "over >= 3 gaps, least-squares line through the per-gap means: slope > 0 and R^2 >= " + fmt(kTol.r2_pass) +
                " (agree); R^2 >= " + fmt(kTol.r2_partial) + ": partial";
  Check k{"linear increase: slope > 0, R^2 >= " + fmt(kTol.r2_pass), CheckStatus::not_measured, ""};
  if (q.by_gap.size() < 3) k.detail = "V_pt at " + std::to_string(q.by_gap.size()) + " gap(s); linearity needs 3";
  else if (!fit) { k.status = CheckStatus::fail; k.detail = "no line: the means do not change with the gap"; }
  else {
    k.detail = "a = " + fmt(fit->a) + " m^3 per D of gap, R^2 = " + fmt(fit->r2, 4) + " over " + std::to_string(fit->points) + " gaps";
    k.status = fit->a <= 0 ? CheckStatus::fail : fit->r2 >= kTol.r2_pass ? CheckStatus::pass
             : fit->r2 >= kTol.r2_partial ? CheckStatus::partial : CheckStatus::fail;
  }
  r.checks = {k};
  r.quantities = {q};
  r.figures = {kFig12};
}

void f7(const Quantity& q, const std::optional<DepositFit>& fit, const json& f, FindingResult& r) {
  const double ref = num_of(f, "delta_c_over_D");
  r.paper = "zero deposit at δ_c = " + fmt(ref) + " D";
  r.criterion = "δ_c/D of the line of F6 (>= 2 gaps, slope > 0): |δ_c/D - " + fmt(ref) + "| <= " + fmt(kTol.delta_c_pass) +
                " (pass), <= " + fmt(kTol.delta_c_partial) + " (partial)";
  Check k{"|δ_c/D - " + fmt(ref) + "| <= " + fmt(kTol.delta_c_pass), CheckStatus::not_measured, ""};
  if (q.by_gap.size() < 2) k.detail = "V_pt at " + std::to_string(q.by_gap.size()) + " gap(s); the fit needs 2";
  else if (!fit || fit->a <= 0) { k.status = CheckStatus::fail; k.detail = "V_pt does not increase with the gap: no δ_c"; }
  else {
    const double e = std::fabs(fit->delta_c_over_D - ref);
    k.status = e <= kTol.delta_c_pass ? CheckStatus::pass : e <= kTol.delta_c_partial ? CheckStatus::partial : CheckStatus::fail;
    k.detail = "δ_c/D = " + fmt(fit->delta_c_over_D) + " (R^2 = " + fmt(fit->r2, 4) + ", " + std::to_string(fit->points) + " gaps)";
  }
  r.checks = {k};
  r.quantities = {q};
  r.figures = {kFig12};
}

void f8(const Ctx& c, const json&, FindingResult& r) {
  const Quantity n = c.quantity("a4.patches_per_100D", "empty patches per 100 D of layer", "1/(100 D)");
  const Quantity lng = c.quantity("a4.long_patches", "patches longer than " + fmt(kTol.long_patch_over_D) + " D", "");
  r.paper = "the number of empty patches falls sharply with the gap; none longer than 2 D at 3.0 D";
  r.criterion = "patch count per 100 D of analysed layer decreasing with the gap (see the trend rule; sharp: largest gap <= " +
                fmt(kTol.sharp_ratio) + " x smallest); at 3 D no patch longer than " + fmt(kTol.long_patch_over_D) + " D in any seed";
  r.checks.push_back(decrease_check(n, "patch count falls sharply with the gap", kTol.sharp_ratio));
  const GapValues* at3 = lng.at(3.0);
  if (!at3) r.checks.push_back(not_measured("at 3 D: no patch longer than 2 D", "no run at 3 D has A4"));
  else r.checks.push_back({"at 3 D: no patch longer than 2 D", at3->stat.max == 0 ? CheckStatus::pass : CheckStatus::fail,
                           "longest-patch count per seed: max " + fmt(at3->stat.max) + " (n = " + std::to_string(at3->stat.n) + ")"});
  r.quantities = {n, lng};
  r.figures = {kFig13};
  for (double g : c.gaps) r.figures.push_back(c.fig("/patch_map.png", "patch_map_", g));
}

void f9(const Ctx& c, const json& f, FindingResult& r) {
  const double lref = num_of(f, "longest_over_D");
  const auto [mlo, mhi] = range_of(f, "mean_over_D");
  const Quantity lg = c.quantity("a5.longest", "longest patch", "D");
  const Quantity mean = c.quantity("a5.mean_length", "mean patch length", "D");
  const Quantity x = c.quantity("a5.longest_x", "x/D of the longest patch", "D");
  const double lo = lref * (1 - kTol.longest_rel), hi = lref * (1 + kTol.longest_rel);
  const double wlo = mlo - kTol.range_widen, whi = mhi + kTol.range_widen;
  r.paper = "at 1.5 D: longest patch " + fmt(lref) + " D (near x/D = 190), mean length " + fmt(mlo) + "-" + fmt(mhi) + " D";
  r.criterion = "at 1.5 D: longest in [" + fmt(lo) + ", " + fmt(hi) + "] D (±" + fmt(100 * kTol.longest_rel) + " %); mean in [" +
                fmt(wlo) + ", " + fmt(whi) + "] D (the paper's range ± " + fmt(kTol.range_widen) +
                " D); the position x/D = 190 is one realisation's and is reported, not judged";
  per_gap_checks(lg, {1.5}, "longest in [" + fmt(lo) + ", " + fmt(hi) + "] D", [&](double v) { return in_range(v, lo, hi); }, r.checks);
  per_gap_checks(mean, {1.5}, "mean length in [" + fmt(wlo) + ", " + fmt(whi) + "] D",
                 [&](double v) { return in_range(v, wlo, whi); }, r.checks);
  r.quantities = {lg, mean, x};
  r.figures = {kFig14, kFig15};
}

void f10(const Ctx& c, const json& f, FindingResult& r) {
  const auto [llo, lhi] = range_of(f, "longest_over_D");
  const double wlo = llo - kTol.range_widen, whi = lhi + kTol.range_widen;
  const Quantity lg = c.quantity("a5.longest", "longest patch", "D");
  r.paper = "at 2.0 D: longest patch " + fmt(llo) + "-" + fmt(lhi) + " D";
  r.criterion = "at 2 D: longest in [" + fmt(wlo) + ", " + fmt(whi) + "] D (the paper's range ± " + fmt(kTol.range_widen) + " D)";
  per_gap_checks(lg, {2.0}, "longest in [" + fmt(wlo) + ", " + fmt(whi) + "] D", [&](double v) { return in_range(v, wlo, whi); }, r.checks);
  r.quantities = {lg};
  r.figures = {kFig14, kFig15};
}

void f11(const Ctx& c, const json&, FindingResult& r) {
  r.paper = "patch frequency falls sharply with patch length; larger gaps have mainly short patches";
  r.criterion = "at each gap with >= " + std::to_string(kTol.min_patches) +
                " patches (seeds pooled): the shortest length has the highest frequency and >= " +
                fmt(100 * kTol.short_share_min) + " % of patches are <= " + fmt(kTol.short_patch_over_D) +
                " D (gaps with fewer patches are not judged); and the mean patch length decreases with the gap (trend rule)";
  Quantity share{"share of patches <= " + fmt(kTol.short_patch_over_D) + " D (pooled)", "", {}};
  for (double g : c.gaps) {
    std::vector<double> lengths;
    std::map<double, double> freq;
    int seeds = 0;
    std::vector<std::string> dirs;
    for (const auto& rd : c.runs)
      if (same_gap(rd.gap, g) && rd.has_patches) {
        ++seeds;
        dirs.push_back(rd.dir);
        lengths.insert(lengths.end(), rd.patch_lengths.begin(), rd.patch_lengths.end());
        for (const auto& [len, hz] : rd.freq_by_length) freq[len] += hz;
      }
    if (seeds == 0) continue;
    const std::string w = "at " + gap_str(g) + ": frequency highest at the shortest length, >= " +
                          fmt(100 * kTol.short_share_min) + " % short";
    // Too few patches say nothing about a distribution (and a large gap is expected to have few).
    if (static_cast<int>(lengths.size()) < kTol.min_patches || freq.empty()) continue;
    const double nshort = std::count_if(lengths.begin(), lengths.end(), [](double l) { return l <= kTol.short_patch_over_D + kGapEps; });
    const double s = nshort / lengths.size();
    double top = 0;
    for (const auto& [len, hz] : freq) top = std::max(top, hz);
    const bool shortest_top = freq.begin()->second >= top;
    share.by_gap.push_back({g, {s}, dirs, stat_of({s})});
    r.checks.push_back({w, (shortest_top && s >= kTol.short_share_min) ? CheckStatus::pass : CheckStatus::fail,
                        "shortest " + fmt(freq.begin()->first) + " D at " + fmt(freq.begin()->second / seeds) + " Hz (highest " +
                            fmt(top / seeds) + " Hz); " + fmt(100 * s) + " % of " + std::to_string(lengths.size()) + " patches short"});
  }
  const Quantity mean = c.quantity("a5.mean_length", "mean patch length", "D");
  r.checks.push_back(decrease_check(mean, "mean patch length decreases with the gap", std::nullopt));
  r.quantities = {share, mean};
  r.figures = {kFig14, kFig15};
}

void f12(const Ctx& c, const json& f, FindingResult& r) {
  const double lref = num_of(f, "longest_over_t0"), hz_ref = num_of(f, "longest_hz");
  const Quantity exp = c.quantity("a6.exp_decay", "exponential fit present (1) or not (0)", "");
  const Quantity tau = c.quantity("a6.tau", "decay time τ", "t0");
  const Quantity lg = c.quantity("a6.max_duration", "longest jam", "t0");
  const Quantity hz = c.quantity("a6.longest_hz", "frequency of the bin holding the longest jam", "Hz");
  r.paper = "at 1.5 D: frequency decays exponentially with the survival time; longest ≈ " + fmt(lref) + " t0 at ≈ " + fmt(hz_ref) + " Hz";
  r.criterion = "at 1.5 D: an exponential f = A exp(-dt/τ) fitted with τ > 0 over >= " + std::to_string(kTol.min_fit_bins) +
                " bins in every seed; |longest dt_j/t0 - " + fmt(lref) + "| <= " + fmt(kTol.longest_jam_abs) +
                ". The " + fmt(hz_ref) + " Hz is one event over the paper's analysed time (1/t), so it is reported, not judged";
  per_gap_checks(exp, {1.5}, "exponential decay fitted (every seed)",
                 [](double v) { return v >= 1.0 ? CheckStatus::pass : v > 0 ? CheckStatus::partial : CheckStatus::fail; }, r.checks);
  per_gap_checks(lg, {1.5}, "|longest - " + fmt(lref) + " t0| <= " + fmt(kTol.longest_jam_abs) + " t0",
                 [&](double v) { return within(v, lref, kTol.longest_jam_abs); }, r.checks);
  r.quantities = {exp, tau, lg, hz, c.quantity("a6.short_baseline_hz", "Poisson baseline, shortest bin", "Hz")};
  r.figures = {kFig16};
  if (c.ran(1.5)) r.figures.push_back(c.fig("/fig16_jams.png", "fig16_jams_", 1.5));
}

void f13(const Ctx& c, const json&, FindingResult& r) {
  const Quantity lg = c.quantity("a6.max_duration", "longest jam", "t0");
  const Quantity sh = c.quantity("a6.short_hz", "frequency of the shortest-duration bin", "Hz");
  r.paper = "the longest jam and the short-jam frequency both fall with the gap; short jams still occur at 3.0 D";
  r.criterion = "longest dt_j and the frequency of the shortest-duration bin each decrease with the gap (trend rule); at 3 D that frequency > 0";
  r.checks.push_back(decrease_check(lg, "longest jam falls with the gap", std::nullopt));
  r.checks.push_back(decrease_check(sh, "short-jam frequency falls with the gap", std::nullopt));
  per_gap_checks(sh, {3.0}, "short jams present (frequency > 0)",
                 [](double v) { return v > 0 ? CheckStatus::pass : CheckStatus::fail; }, r.checks);
  r.quantities = {lg, sh, c.quantity("a6.short_baseline_hz", "Poisson baseline, shortest bin", "Hz"),
                  c.quantity("a6.n_jams", "jams", "")};
  r.figures = {kFig16};
}

void f14(const Ctx& c, const json&, FindingResult& r) {
  const Quantity n = c.quantity("a7.n_peaks", "negative peaks p_x < -1", "");
  const Quantity rate = c.quantity("a7.rate_hz", "negative-peak rate", "Hz");
  r.paper = "many large negative wake-momentum peaks at 1.5 D, fewer as the gap grows";
  r.criterion = "at 1.5 D: >= " + std::to_string(kTol.many_bursts) + " peaks below the threshold (1-" +
                std::to_string(kTol.many_bursts - 1) + ": partial); the peak rate decreases with the gap (trend rule)";
  per_gap_checks(n, {1.5}, ">= " + std::to_string(kTol.many_bursts) + " negative peaks", [](double v) {
    return v >= kTol.many_bursts ? CheckStatus::pass : v >= 1 ? CheckStatus::partial : CheckStatus::fail;
  }, r.checks);
  r.checks.push_back(decrease_check(rate, "fewer bursts as the gap grows", std::nullopt));
  r.quantities = {n, rate};
  // Shown, not judged: the backward part of p_x alone (runs that recorded wake_detail.csv), which
  // tells a burst hidden under the forward-dragged layer from no burst at all.
  for (const auto& q : {c.quantity("a7.back_n_peaks", "negative peaks of the backward part alone < -1", ""),
                        c.quantity("a7.back_min_px", "lowest backward part of p_x", ""),
                        c.quantity("a7.back_ux_min", "fastest backward clump u_x/U", "")})
    if (!q.by_gap.empty()) r.quantities.push_back(q);
  for (double g : c.gaps) r.figures.push_back(c.fig("/fig17_wake.png", "fig17_wake_", g));
}

void f15(const Ctx& c, const json&, FindingResult& r) {
  const Quantity heap = c.quantity("a8.heap_ratio_large", "largest class: volume fraction heap / initial heap", "");
  const Quantity layer = c.quantity("a8.layer_ratio_large", "largest class: volume fraction layer / initial heap", "");
  r.paper = "at narrow gaps the heap before the blade is enriched in large particles; the layer at 1.5 D lacks them";
  r.criterion = "largest size class (largest volume per clump): at every gap < " + fmt(kTol.narrow_gap_below) +
                " D heap/initial volume-fraction ratio >= " + fmt(kTol.enriched) + "; at 1.5 D layer/initial ratio <= " + fmt(kTol.depleted);
  per_gap_checks(heap, c.gaps_to_check([](double g) { return g < kTol.narrow_gap_below - kGapEps; }),
                 "heap enriched in large (ratio >= " + fmt(kTol.enriched) + ")",
                 [](double v) { return v >= kTol.enriched ? CheckStatus::pass : CheckStatus::fail; }, r.checks);
  per_gap_checks(layer, {1.5}, "layer depleted of large (ratio <= " + fmt(kTol.depleted) + ")",
                 [](double v) { return v <= kTol.depleted ? CheckStatus::pass : CheckStatus::fail; }, r.checks);
  r.quantities = {heap, layer};
  for (double g : c.gaps) r.figures.push_back(c.fig("/fig_segregation.png", "fig_segregation_", g));
}

// ---------------------------------------------------------------------------------------------
// Conditions.

// The value of `key` in [section] of a TOML text, without its comment and quotes ("" when absent).
// A line scan is enough: scene.toml is written by `spreadlab run` one key per line.
std::string scene_value(const std::string& text, const std::string& section, const std::string& key) {
  std::string cur;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    at = end + 1;
    const size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    line = line.substr(b);
    if (line[0] == '[') { cur = line.substr(1, line.find(']') - 1); continue; }
    if (cur != section || line.compare(0, key.size(), key) != 0) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos || line.find_first_not_of(" \t", key.size()) != eq) continue;
    std::string v = line.substr(eq + 1);
    bool quoted = false;
    size_t cut = std::string::npos;
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] == '"') quoted = !quoted;
      if (v[i] == '#' && !quoted) { cut = i; break; }
    }
    v = v.substr(0, cut);
    const size_t s = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t\r");
    v = s == std::string::npos ? "" : v.substr(s, e - s + 1);
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    return v;
  }
  return "";
}

json run_conditions(const ValidationRun& r, const RunData& d) {
  json c = {{"dir", r.dir}, {"gap_over_D", d.gap}};
  c["seed"] = d.seed ? json(*d.seed) : json(nullptr);
  for (const char* k : {"clumps", "spheres", "D", "speed", "t0", "length_over_D", "width_over_D", "contact_law",
                        "state_hash", "spread_time_s"})
    if (r.run.is_object() && r.run.contains(k)) c[k] = r.run[k];
  if (const json* w = find_path(r.analysis, "run.analysis_window"))
    if (auto from = opt_num(*w, "x_from_over_D", r.analysis_name), to = opt_num(*w, "x_to_over_D", r.analysis_name); from && to)
      c["analysed_over_D"] = *to - *from;
  std::string commit = "not recorded";
  for (const char* k : {"commit", "git_commit", "source_commit", "version"})
    if (r.run.is_object() && r.run.contains(k) && r.run[k].is_string()) { commit = r.run[k].get<std::string>(); break; }
  c["commit"] = commit;
  c["scene"] = r.scene_name.empty() ? json(nullptr) : json(r.scene_name);
  if (!r.archived_from.empty()) c["archived_from"] = r.archived_from;
  for (const auto& [sec, key] : {std::pair{"powder", "shape"}, std::pair{"powder", "shapes_file"}, std::pair{"run", "layer_length_over_D"},
                                 std::pair{"contact", "normal"}})
    if (std::string v = scene_value(r.scene_text, sec, key); !v.empty()) c[std::string("scene_") + key] = v;
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string archive_label(const ValidationRun& r) {
  std::string label = "run";
  if (const json* g = r.analysis.is_object() ? find_path(r.analysis, "gap_over_D") : nullptr; g && g->is_number())
    label = gap_file(g->get<double>());
  if (r.run.is_object() && r.run.contains("seed") && r.run["seed"].is_number()) {
    const double seed = r.run["seed"].get<double>();
    label += "-seed" + (seed == std::floor(seed) && std::fabs(seed) < 1e15 ? std::to_string(static_cast<long long>(seed)) : fmt(seed, 6));
  }
  if (const std::string h = state_hash_of(r); !h.empty()) label += "-" + h.substr(0, 8);
  return label;
}

Stat stat_of(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

const char* to_string(CheckStatus s) {
  switch (s) {
    case CheckStatus::pass: return "pass";
    case CheckStatus::partial: return "partial";
    case CheckStatus::fail: return "fail";
    case CheckStatus::not_measured: break;
  }
  return "not measured";
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::agree: return "agree";
    case Verdict::partly: return "partly";
    case Verdict::disagree: return "disagree";
    case Verdict::not_measured: break;
  }
  return "not measured";
}

Verdict combine(const std::vector<CheckStatus>& checks) {
  int measured = 0, pass = 0, some = 0;
  for (auto s : checks) {
    if (s == CheckStatus::not_measured) continue;
    ++measured;
    pass += s == CheckStatus::pass;
    some += s == CheckStatus::pass || s == CheckStatus::partial;
  }
  if (measured == 0) return Verdict::not_measured;
  if (pass == static_cast<int>(checks.size())) return Verdict::agree;
  if (some == 0) return Verdict::disagree;
  return Verdict::partly;
}

const GapValues* Quantity::at(double gap_over_D) const {
  for (const auto& g : by_gap)
    if (same_gap(g.gap_over_D, gap_over_D)) return &g;
  return nullptr;
}

void check_findings(const json& f, const std::string& name) {
  if (!f.is_object()) throw InputError(name + ": not a JSON object");
  if (!f.contains("findings") || !f["findings"].is_array()) throw InputError(name + ": key 'findings' must be an array");
  if (f.contains("conditions")) {
    if (!f["conditions"].is_object()) throw InputError(name + ": key 'conditions' must be an object");
    if (f["conditions"].contains("gaps_over_D")) num_array(f["conditions"], "gaps_over_D", name + ": conditions");
  }
  std::set<int> seen;
  for (size_t i = 0; i < f["findings"].size(); ++i) {
    const json& e = f["findings"][i];
    const std::string where = name + ": findings[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(where + ": not an object");
    if (!e.contains("id") || !e["id"].is_number_integer()) throw InputError(where + ": key 'id' must be an integer");
    const int id = e["id"].get<int>();
    const auto rule = rules().find(id);
    if (rule == rules().end())
      throw InputError(where + ": unknown finding id " + std::to_string(id) + " (known: 1-" + std::to_string(rules().rbegin()->first) + ")");
    if (!seen.insert(id).second) throw InputError(where + ": finding id " + std::to_string(id) + " is listed twice");
    const std::string fw = where + " (id " + std::to_string(id) + ")";
    for (const char* k : {"analysis", "text"})
      if (!e.contains(k) || !e[k].is_string()) throw InputError(fw + ": key '" + std::string(k) + "' must be a string");
    if (e["analysis"].get<std::string>() != rule->second.analysis)
      throw InputError(fw + ": analysis '" + e["analysis"].get<std::string>() + "' but this finding is checked by " + rule->second.analysis);
    for (const char* k : rule->second.numbers)
      if (!e.contains(k) || !e[k].is_number()) throw InputError(fw + ": key '" + std::string(k) + "' must be a number");
    for (const char* k : rule->second.ranges)
      if (!e.contains(k) || !e[k].is_array() || e[k].size() != 2 || !e[k][0].is_number() || !e[k][1].is_number() ||
          e[k][0].get<double>() > e[k][1].get<double>())
        throw InputError(fw + ": key '" + std::string(k) + "' must be [lo, hi] with lo <= hi");
  }
}

ValidationResult validate_runs(const std::vector<ValidationRun>& runs, const json& findings, const std::string& findings_name) {
  check_findings(findings, findings_name);
  ValidationResult res;
  Ctx c;
  std::vector<std::pair<RunData, const ValidationRun*>> data;
  for (const auto& r : runs) data.push_back({run_data(r), &r});
  std::stable_sort(data.begin(), data.end(), [](const auto& a, const auto& b) {
    if (!same_gap(a.first.gap, b.first.gap)) return a.first.gap < b.first.gap;
    return a.first.seed.value_or(0) < b.first.seed.value_or(0);
  });
  for (const auto& [d, r] : data) {
    c.runs.push_back(d);
    if (c.gaps.empty() || !same_gap(c.gaps.back(), d.gap)) c.gaps.push_back(d.gap);
    res.runs.push_back(run_conditions(*r, d));
  }
  if (const json* pg = find_path(findings, "conditions.gaps_over_D")) c.paper_gaps = pg->get<std::vector<double>>();
  std::sort(c.paper_gaps.begin(), c.paper_gaps.end());
  res.gaps = c.gaps;
  res.paper_gaps = c.paper_gaps;
  res.paper_conditions = findings.value("conditions", json::object());
  res.findings_source = findings.value("source", "");

  // Per-gap figures: those of the first run (lowest seed) at each gap that has them, kept in the
  // run's archive folder.
  for (double g : c.gaps)
    for (const char* file : {"patch_map.png", "fig17_wake.png", "fig_segregation.png", "fig16_jams.png"})
      for (const auto& [d, r] : data)
        if (same_gap(d.gap, g) && r->figures.count(file)) {
          const std::string label = r->label.empty() ? archive_label(*r) : r->label;
          c.copies.push_back({r->dir + "/analysis/" + file, "runs/" + label + "/analysis/" + file});
          c.copy_gaps.push_back(g);
          break;
        }
  res.copies = c.copies;

  res.deposit = deposit_quantity(c, &res.warnings);
  const Quantity& dep = res.deposit;
  res.deposit_fit = fit_means(dep);
  for (const json& f : findings["findings"]) {
    FindingResult r;
    r.id = f["id"].get<int>();
    r.analysis = f["analysis"].get<std::string>();
    r.text = f["text"].get<std::string>();
    switch (r.id) {
      case 1: f1(c, f, r); break;
      case 2: f2(c, f, r); break;
      case 3: f3(c, f, r); break;
      case 4: f4(c, f, r); break;
      case 5: f5(c, f, r); break;
      case 6: f6(dep, res.deposit_fit, r); break;
      case 7: f7(dep, res.deposit_fit, f, r); break;
      case 8: f8(c, f, r); break;
      case 9: f9(c, f, r); break;
      case 10: f10(c, f, r); break;
      case 11: f11(c, f, r); break;
      case 12: f12(c, f, r); break;
      case 13: f13(c, f, r); break;
      case 14: f14(c, f, r); break;
      default: f15(c, f, r); break;
    }
    std::vector<CheckStatus> st;
    for (const auto& k : r.checks) st.push_back(k.status);
    r.verdict = combine(st);
    res.findings.push_back(std::move(r));
  }
  std::sort(res.findings.begin(), res.findings.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return res;
}

// ---------------------------------------------------------------------------------------------
// Text outputs.

namespace {

const char* kProseBegin = "<!-- validation:prose:begin (kept when the report is regenerated) -->";
const char* kProseEnd = "<!-- validation:prose:end -->";

std::string cell(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '|') o += "\\|";
    else if (ch == '\n') o += ' ';
    else o += ch;
  }
  return o;
}

std::string list_gaps(const std::vector<double>& g) {
  std::string o;
  for (size_t i = 0; i < g.size(); ++i) o += (i ? ", " : "") + fmt(g[i], 4);
  return o.empty() ? "none" : o;
}

int passed(const FindingResult& f) {
  return static_cast<int>(std::count_if(f.checks.begin(), f.checks.end(), [](const Check& k) { return k.status == CheckStatus::pass; }));
}

// The distinct values of a run condition, joined ("—" when no run records it).
std::string run_values(const ValidationResult& r, const std::string& key) {
  std::vector<std::string> seen;
  for (const auto& c : r.runs) {
    if (!c.contains(key) || c[key].is_null()) continue;
    const std::string v = c[key].is_string() ? c[key].get<std::string>() : c[key].is_number() ? fmt(c[key].get<double>(), 6) : c[key].dump();
    if (std::find(seen.begin(), seen.end(), v) == seen.end()) seen.push_back(v);
  }
  std::string o;
  for (size_t i = 0; i < seen.size(); ++i) o += (i ? ", " : "") + seen[i];
  return o.empty() ? "—" : o;
}

std::string paper_value(const json& c, const std::string& key) {
  if (!c.contains(key)) return "—";
  const json& v = c[key];
  if (v.is_number()) return fmt(v.get<double>(), 6);
  if (v.is_array()) {
    std::string o;
    const char* sep = key == "domain_over_D" ? " × " : ", ";
    for (size_t i = 0; i < v.size(); ++i) o += (i ? sep : "") + (v[i].is_number() ? fmt(v[i].get<double>(), 6) : v[i].dump());
    return o;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

void conditions_md(const ValidationResult& r, std::string& md) {
  md += "## Conditions\n\n| | Paper | Runs |\n|---|---|---|\n";
  const json& p = r.paper_conditions;
  std::string domain = "—";
  if (run_values(r, "length_over_D") != "—") domain = run_values(r, "length_over_D") + " × " + run_values(r, "width_over_D");
  const std::vector<std::array<std::string, 3>> rows = {
      {"D (m)", paper_value(p, "D_m"), run_values(r, "D")},
      {"U (m/s)", paper_value(p, "U_m_per_s"), run_values(r, "speed")},
      {"t0 = D/U (s)", paper_value(p, "t0_s"), run_values(r, "t0")},
      {"gaps δ/D", paper_value(p, "gaps_over_D"), list_gaps(r.gaps)},
      {"domain L × W (D)", paper_value(p, "domain_over_D"), domain},
      {"clumps", paper_value(p, "clumps"), run_values(r, "clumps")},
      {"layer length (D)", paper_value(p, "layer_over_D"), run_values(r, "scene_layer_length_over_D")},
      {"analysed length (D)", paper_value(p, "analysed_over_D"), run_values(r, "analysed_over_D")},
      {"seeds", paper_value(p, "seeds"), run_values(r, "seed")},
  };
  for (const auto& row : rows) md += "| " + row[0] + " | " + cell(row[1]) + " | " + cell(row[2]) + " |\n";
  std::vector<double> missing;
  for (double g : r.paper_gaps)
    if (std::none_of(r.gaps.begin(), r.gaps.end(), [&](double x) { return same_gap(x, g); })) missing.push_back(g);
  md += "\nPaper gaps not run: " + list_gaps(missing) + ".\n\n";
  md += "| Run | δ/D | seed | clumps | domain (D) | analysed (D) | contact law | shape | scene | commit | state hash |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto v = [](const json& c, const char* k) -> std::string {
    if (!c.contains(k) || c[k].is_null()) return "—";
    return c[k].is_string() ? c[k].get<std::string>() : c[k].is_number() ? fmt(c[k].get<double>(), 6) : c[k].dump();
  };
  for (const auto& c : r.runs)
    md += "| " + cell(v(c, "dir")) + " | " + v(c, "gap_over_D") + " | " + v(c, "seed") + " | " + v(c, "clumps") + " | " +
          v(c, "length_over_D") + " × " + v(c, "width_over_D") + " | " + v(c, "analysed_over_D") + " | " + cell(v(c, "contact_law")) +
          " | " + cell(v(c, "scene_shape")) + " | " + cell(v(c, "scene")) + " | " + cell(v(c, "commit")) + " | " + v(c, "state_hash") + " |\n";
  md += "\n";
}

std::string check_line(const Check& k, const char* sep) {
  return std::string(to_string(k.status)) + sep + k.what + (k.detail.empty() ? "" : " — " + k.detail);
}

void finding_md(const FindingResult& f, const std::set<std::string>& available, const std::string& fig_dir, std::string& md) {
  md += "<a id=\"f" + std::to_string(f.id) + "\"></a>\n### F" + std::to_string(f.id) + " (" + f.analysis + "): " + f.text + "\n\n";
  md += "- Paper: " + f.paper + "\n- Criterion: " + f.criterion + "\n- **Verdict: " + to_string(f.verdict) + "** (" +
        std::to_string(passed(f)) + " of " + std::to_string(f.checks.size()) + " checks pass)\n\nChecks:\n\n";
  for (const auto& k : f.checks) md += "- " + check_line(k, " — ") + "\n";
  md += "\nValues (per gap over the seeds):\n\n| Quantity | δ/D | mean | sd | min | max | n |\n|---|---|---|---|---|---|---|\n";
  bool any = false;
  for (const auto& q : f.quantities)
    for (const auto& g : q.by_gap) {
      any = true;
      md += "| " + cell(q.name) + (q.unit.empty() ? "" : " (" + q.unit + ")") + " | " + fmt(g.gap_over_D, 4) + " | " + fmt(g.stat.mean, 4) +
            " | " + fmt(g.stat.sd, 2) + " | " + fmt(g.stat.min, 4) + " | " + fmt(g.stat.max, 4) + " | " + std::to_string(g.stat.n) + " |\n";
    }
  if (!any) md += "| (no run has the inputs of this finding) | | | | | | |\n";
  md += "\n";
  for (const auto& fig : f.figures)
    md += available.count(fig) ? "![F" + std::to_string(f.id) + ": " + fig + "](" + fig_dir + "/" + fig + ")\n"
                               : "_Figure " + fig + " not available (no input provides it or it could not be drawn)._\n";
  md += "\n";
}

bool any_failed(const FindingResult& f) {
  return std::any_of(f.checks.begin(), f.checks.end(), [](const Check& k) {
    return k.status == CheckStatus::fail || k.status == CheckStatus::partial;
  });
}

// A finding and its checks that failed or were partial; the not-measured ones are only counted
// (they are a gap in the inputs, not a disagreement).
void failed_checks_md(const FindingResult& f, std::string& md) {
  md += "- [F" + std::to_string(f.id) + "](#f" + std::to_string(f.id) + ") (" + f.analysis + "): " + f.text + "\n";
  int missing = 0;
  for (const auto& k : f.checks) {
    if (k.status == CheckStatus::not_measured) ++missing;
    else if (k.status != CheckStatus::pass) md += "  - " + check_line(k, ": ") + "\n";
  }
  if (missing) md += "  - and " + std::to_string(missing) + " check(s) not measured\n";
}

void id_list_md(const ValidationResult& r, const std::function<bool(const FindingResult&)>& keep, std::string& md) {
  bool any = false;
  for (const auto& f : r.findings)
    if (keep(f)) md += std::string(any ? ", " : " ") + "[F" + std::to_string(f.id) + "](#f" + std::to_string(f.id) + ")", any = true;
  md += any ? ".\n\n" : " none.\n\n";
}

void disagreements_md(const ValidationResult& r, const std::string& prose, std::string& md) {
  md += "## Investigation of disagreements\n\n"
        "Auto-generated: the findings that disagree, then those that partly agree because a check failed, each with "
        "the checks that did not pass. The explanation is written by hand in the marked part below.\n\n";
  md += "Disagree:\n\n";
  bool any = false;
  for (const auto& f : r.findings)
    if (f.verdict == Verdict::disagree) failed_checks_md(f, md), any = true;
  md += any ? "\n" : "- none\n\n";
  md += "Partly (a check failed or was partial):\n\n";
  any = false;
  for (const auto& f : r.findings)
    if (f.verdict == Verdict::partly && any_failed(f)) failed_checks_md(f, md), any = true;
  md += any ? "\n" : "- none\n\n";
  md += "Partly only because some checks could not be measured:";
  id_list_md(r, [](const FindingResult& f) { return f.verdict == Verdict::partly && !any_failed(f); }, md);
  md += "Not measured:";
  id_list_md(r, [](const FindingResult& f) { return f.verdict == Verdict::not_measured; }, md);
  md += std::string(kProseBegin) + "\n" + (prose.empty() ? "_To be written: why each disagreeing finding disagrees._\n" : prose) + kProseEnd + "\n";
}

json quantity_json(const Quantity& q) {
  json g = json::array();
  for (const auto& v : q.by_gap)
    g.push_back({{"gap_over_D", v.gap_over_D}, {"n", v.stat.n}, {"mean", v.stat.mean}, {"sd", v.stat.sd}, {"min", v.stat.min},
                 {"max", v.stat.max}, {"values", v.values}, {"runs", v.runs}});
  return {{"name", q.name}, {"unit", q.unit}, {"by_gap", g}};
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

}  // namespace

std::string validation_markdown(const ValidationResult& r, const std::set<std::string>& available, const std::string& fig_dir,
                                const std::string& command_line, const std::string& prose) {
  std::string md = "# Validation against Nan et al. 2018\n\n"
                   "<!-- Generated by spreadlab validate: regenerate rather than edit, except the marked prose section. -->\n\n";
  md += "Generated by `" + command_line + "`.\n";
  if (!r.findings_source.empty()) md += "Reference values: " + r.findings_source + ".\n";
  md += "Every number below comes from the runs' analysis summaries; `" + fig_dir + "/validation.json` holds them all.\n\n";
  std::map<Verdict, int> count;
  for (const auto& f : r.findings) ++count[f.verdict];
  md += "## Summary\n\n" + std::to_string(count[Verdict::agree]) + " agree, " + std::to_string(count[Verdict::partly]) + " partly, " +
        std::to_string(count[Verdict::disagree]) + " disagree, " + std::to_string(count[Verdict::not_measured]) + " not measured (of " +
        std::to_string(r.findings.size()) + " findings; gaps run: " + list_gaps(r.gaps) + " D).\n\n";
  md += "| Finding | Analysis | Paper | Verdict | Checks passed | Figure |\n|---|---|---|---|---|---|\n";
  for (const auto& f : r.findings) {
    std::string fig = "—";
    for (const auto& x : f.figures)
      if (available.count(x)) { fig = "[" + x + "](" + fig_dir + "/" + x + ")"; break; }
    md += "| [F" + std::to_string(f.id) + "](#f" + std::to_string(f.id) + ") | " + f.analysis + " | " + cell(f.text) + " | **" +
          to_string(f.verdict) + "** | " + std::to_string(passed(f)) + "/" + std::to_string(f.checks.size()) + " | " + fig + " |\n";
  }
  md += "\n## How the verdicts are made\n\n"
        "- Runs are grouped by δ/D. Values are the mean ± standard deviation [min, max] over the seeds at a gap (n runs); "
        "every check is decided on the per-gap mean.\n"
        "- Each finding is split into checks, each pass, partial, fail or not measured (its input is missing: a gap "
        "not run, an analysis skipped). Verdict: **agree** when every check passes; **not measured** when none could be "
        "measured; **disagree** when no measured check passes or is partial; **partly** otherwise — including when every "
        "measured check passes but some could not be measured (a claim about every gap is not confirmed by some gaps).\n"
        "- Trend rule (\"falls with the gap\"), on the per-gap means in increasing gap: pass when the mean never rises "
        "from one gap to the next, the largest gap's mean is below the smallest's (for \"sharply\": at most " +
        fmt(kTol.sharp_ratio) + " times it) and at least " + std::to_string(kTol.trend_min_gaps) +
        " gaps were run; partial when the largest gap's mean is below the smallest's but one of those fails; fail otherwise.\n"
        "- Figures: the cross-gap ones (`*_by_gap.png`) draw the lowest seed of each gap; the per-gap ones "
        "(patch map, Fig. 16 and 17, segregation) are that run's own, kept in its archive folder `runs/<gap-seed-hash>/` "
        "with the summaries this report is made from (`spreadlab validate <figure folder>/runs` regenerates it); Fig. 12 "
        "shows every run with the line fitted to the per-gap means.\n"
        "- The tolerance of every check is written beside it. The paper gives one run per gap, so its own scatter is "
        "unknown; the tolerances are what a difference of about one bin, or 10-30 %, allows.\n\n";
  conditions_md(r, md);
  if (!r.warnings.empty()) {
    md += "Notes:\n\n";
    for (const auto& w : r.warnings) md += "- " + w + "\n";
    md += "\n";
  }
  md += "## Findings\n\n";
  for (const auto& f : r.findings) finding_md(f, available, fig_dir, md);
  disagreements_md(r, prose, md);
  return md;
}

json validation_json(const ValidationResult& r) {
  json j;
  j["source"] = r.findings_source;
  j["gaps_over_D"] = r.gaps;
  j["paper_gaps_over_D"] = r.paper_gaps;
  j["paper_conditions"] = r.paper_conditions;
  j["runs"] = r.runs;
  j["deposit"] = quantity_json(r.deposit);
  j["deposit_fit"] = r.deposit_fit ? json{{"a_m3_per_gap_over_D", r.deposit_fit->a}, {"delta_c_over_D", r.deposit_fit->delta_c_over_D},
                                          {"r2", r.deposit_fit->r2}, {"points", r.deposit_fit->points}, {"on", "per-gap means"}}
                                    : json(nullptr);
  json counts = json::object();
  for (Verdict v : {Verdict::agree, Verdict::partly, Verdict::disagree, Verdict::not_measured}) counts[to_string(v)] = 0;
  json fs = json::array();
  for (const auto& f : r.findings) {
    counts[to_string(f.verdict)] = counts[to_string(f.verdict)].get<int>() + 1;
    json checks = json::array(), qs = json::array();
    for (const auto& k : f.checks) checks.push_back({{"what", k.what}, {"status", to_string(k.status)}, {"detail", k.detail}});
    for (const auto& q : f.quantities) qs.push_back(quantity_json(q));
    fs.push_back({{"id", f.id}, {"analysis", f.analysis}, {"text", f.text}, {"paper", f.paper}, {"criterion", f.criterion},
                  {"verdict", to_string(f.verdict)}, {"checks", checks}, {"quantities", qs}, {"figures", f.figures}});
  }
  j["verdicts"] = counts;
  j["findings"] = fs;
  j["warnings"] = r.warnings;
  return j;
}

std::string validation_values_csv(const ValidationResult& r) {
  std::string o = "finding,quantity,unit,gap_over_D,n,mean,sd,min,max\n";
  for (const auto& f : r.findings)
    for (const auto& q : f.quantities)
      for (const auto& g : q.by_gap)
        o += std::to_string(f.id) + "," + csv_text(q.name) + "," + csv_text(q.unit) + "," + json(g.gap_over_D).dump() + "," +
             std::to_string(g.stat.n) + "," + json(g.stat.mean).dump() + "," + json(g.stat.sd).dump() + "," + json(g.stat.min).dump() +
             "," + json(g.stat.max).dump() + "\n";
  return o;
}

std::string validation_findings_csv(const ValidationResult& r) {
  std::string o = "id,analysis,verdict,checks_passed,checks\n";
  for (const auto& f : r.findings)
    o += std::to_string(f.id) + "," + f.analysis + "," + to_string(f.verdict) + "," + std::to_string(passed(f)) + "," +
         std::to_string(f.checks.size()) + "\n";
  return o;
}

std::string validation_deposit_csv(const ValidationResult& r) {
  std::string o = "run,gap_over_D,deposited_volume_m3\n";
  for (const auto& g : r.deposit.by_gap)
    for (size_t i = 0; i < g.values.size(); ++i)
      o += csv_text(g.runs[i]) + "," + json(g.gap_over_D).dump() + "," + json(g.values[i]).dump() + "\n";
  return o;
}

std::string carry_prose(const std::string& old) {
  const size_t b = old.find(kProseBegin);
  if (b == std::string::npos) return "";
  const size_t from = b + std::string(kProseBegin).size() + 1;
  const size_t e = old.find(kProseEnd, from);
  if (e == std::string::npos || from > e) return "";
  return old.substr(from, e - from);
}

// ---------------------------------------------------------------------------------------------
// Files.

namespace {

namespace fs = std::filesystem;

ValidationRun load_run(const std::string& dir) {
  ValidationRun r;
  r.dir = dir;
  if (fs::is_regular_file(dir + "/archive.json")) {
    const json a = read_json_input(dir + "/archive.json");
    if (!a.is_object() || !a.contains("archived_from") || !a["archived_from"].is_string())
      throw InputError(dir + "/archive.json: key 'archived_from' must be a string");
    r.archived_from = a["archived_from"].get<std::string>();
  }
  r.analysis_name = dir + "/analysis/summary.json";
  if (!fs::is_regular_file(r.analysis_name))
    throw InputError(r.analysis_name + ": missing (run `spreadlab analyze " + dir + "` first)");
  r.analysis = read_json_input(r.analysis_name);
  if (fs::is_regular_file(dir + "/summary.json")) r.run = read_json_input(dir + "/summary.json");
  if (fs::is_regular_file(dir + "/scene.toml")) {
    r.scene_name = dir + "/scene.toml";
    r.scene_text = read_text_file(r.scene_name);
  }
  for (const auto& e : fs::directory_iterator(dir + "/analysis"))
    if (e.is_regular_file() && e.path().extension() == ".png") r.figures.insert(e.path().filename().string());
  return r;
}


}  // namespace

json read_json_input(const std::string& path) {
  try {
    return json::parse(read_text_file(path));
  } catch (const json::parse_error& e) {
    throw InputError(path + ": invalid JSON: " + e.what());
  }
}

std::vector<ValidationRun> load_validation_inputs(const std::vector<std::string>& dirs, std::vector<std::string>* warnings) {
  std::vector<ValidationRun> runs;
  std::set<std::string> seen;
  std::map<std::string, size_t> by_label;  // archive label -> index in runs
  auto add = [&](const std::string& dir) {
    std::error_code ec;
    const std::string key = fs::weakly_canonical(dir, ec).string();
    if (!seen.insert(ec ? dir : key).second) return;  // the same run named twice counts once
    ValidationRun r = load_run(dir);
    // An archived run keeps its folder's name; a live one gets the label of its contents.
    const std::string base = r.archived_from.empty() ? archive_label(r) : fs::path(dir).filename().string();
    const std::string hash = state_hash_of(r);
    if (auto it = by_label.find(base); it != by_label.end() && !hash.empty() && state_hash_of(runs[it->second]) == hash) {
      if (warnings)
        warnings->push_back("warning: " + dir + " is the same run as " + runs[it->second].dir + " (state hash " + hash + "): counted once");
      return;
    }
    r.label = base;
    for (int k = 2; by_label.count(r.label); ++k) r.label = base + "-" + std::to_string(k);
    by_label[r.label] = runs.size();
    runs.push_back(std::move(r));
  };
  for (std::string d : dirs) {
    while (d.size() > 1 && d.back() == '/') d.pop_back();
    if (!fs::is_directory(d)) throw InputError(d + ": not a directory");
    const std::string sweep = d + "/sweep.json";
    if (!fs::is_regular_file(sweep) && !fs::exists(d + "/analysis")) {
      // A report's archive: every sub-folder with an archive.json, in name order.
      std::vector<std::string> archived;
      for (const auto& e : fs::directory_iterator(d))
        if (e.is_directory() && fs::is_regular_file(e.path() / "archive.json")) archived.push_back(e.path().string());
      std::sort(archived.begin(), archived.end());
      if (!archived.empty()) {
        for (const auto& a : archived) add(a);
        continue;
      }
    }
    if (!fs::is_regular_file(sweep)) { add(d); continue; }
    const json m = read_json_input(sweep);
    if (!m.contains("runs") || !m["runs"].is_array()) throw InputError(sweep + ": key 'runs' must be an array");
    for (const auto& r : m["runs"]) {
      if (!r.is_object() || !r.contains("dir") || !r["dir"].is_string()) throw InputError(sweep + ": each run needs a string 'dir'");
      const std::string rd = d + "/" + r["dir"].get<std::string>();
      if (fs::is_regular_file(rd + "/analysis/summary.json")) add(rd);
      else if (warnings)
        warnings->push_back("warning: " + rd + " (status " + r.value("status", "?") + ") has no analysis/summary.json: not used");
    }
  }
  if (runs.empty()) throw InputError("validate: no analysed run in the inputs");
  return runs;
}

OutputSet validation_outputs(const std::vector<ValidationRun>& runs, const json& findings, const std::string& findings_name,
                             const std::string& command_line, const std::string& prose) {
  const std::string dir = "validation";
  ValidationResult r = validate_runs(runs, findings, findings_name);
  OutputSet out;
  std::set<std::string> available;
  auto add_png = [&](const std::string& name, std::string bytes) {
    available.insert(name);
    out.add(dir + "/" + name, std::move(bytes));
  };
  for (const auto& c : r.copies) add_png(c.name, read_text_file(c.source));
  // The archive: what each run gives the report, under its label.
  for (const auto& run : runs) {
    const std::string a = dir + "/runs/" + (run.label.empty() ? archive_label(run) : run.label);
    const std::string from = run.archived_from.empty() ? run.dir : run.archived_from;
    out.add(a + "/archive.json", json({{"archived_from", from},
                                       {"what", "the inputs of spreadlab validate from this run; regenerate with "
                                                "spreadlab validate <this folder's parent> ..."}})
                                         .dump(2) + "\n");
    out.add(a + "/analysis/summary.json", run.analysis.dump(2) + "\n");
    if (!run.run.is_null()) out.add(a + "/summary.json", run.run.dump(2) + "\n");
    if (!run.scene_text.empty()) out.add(a + "/scene.toml", run.scene_text);
  }

  // Cross-gap curves: the first run (lowest seed) of each gap, so that every curve is one gap.
  std::vector<json> reps;
  for (double g : r.gaps)
    for (const auto& run : runs)
      if (same_gap(run.analysis.value("gap_over_D", -1.0), g)) { reps.push_back(run.analysis); break; }
  try {
    OutputSet cross = cross_run_analysis(reps);
    for (auto& f : cross.files)
      if (f.name.size() > 4 && f.name.substr(f.name.size() - 4) == ".png" && f.name != kFig12) add_png(f.name, std::move(f.bytes));
    for (const auto& w : cross.warnings)
      if (w.find("A3") == std::string::npos) r.warnings.push_back(w);  // A3 is fitted and drawn here
  } catch (const std::exception& e) {
    r.warnings.push_back(std::string("warning: cross-gap figures not drawn: ") + e.what());
  }
  std::vector<double> g, v;
  for (const auto& x : r.deposit.by_gap)
    for (double val : x.values) g.push_back(x.gap_over_D), v.push_back(val);
  if (!g.empty()) {
    std::string err;
    if (auto png = render_plot(fig12_deposit(g, v, r.deposit_fit), &err)) add_png(kFig12, std::move(*png));
    else r.warnings.push_back("warning: " + kFig12 + " not drawn: " + err);
  }

  out.add("validation.md", validation_markdown(r, available, dir, command_line, prose));
  out.add(dir + "/validation.json", validation_json(r).dump(2) + "\n");
  out.add(dir + "/values.csv", validation_values_csv(r));
  out.add(dir + "/findings.csv", validation_findings_csv(r));
  out.add(dir + "/deposit.csv", validation_deposit_csv(r));
  out.warnings = r.warnings;
  return out;
}

}  // namespace spreadlab::analysis
