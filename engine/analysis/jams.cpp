#include "engine/analysis/jams.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
int bin_of(double d_over_t0, double b) { return static_cast<int>(std::floor(d_over_t0 / b + 1e-6)); }
}  // namespace

std::optional<ExpFit> fit_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                      const std::vector<double>& w) {
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!(y[i] > 0.0) || !(w[i] > 0.0)) continue;
    const double ly = std::log(y[i]);
    sw += w[i];
    sx += w[i] * x[i];
    sy += w[i] * ly;
    sxx += w[i] * x[i] * x[i];
    sxy += w[i] * x[i] * ly;
    ++n;
  }
  if (n < 2) return std::nullopt;
  const double den = sw * sxx - sx * sx;
  if (!(std::fabs(den) > 1e-300 * (sw * sxx + 1e-300))) return std::nullopt;
  const double slope = (sw * sxy - sx * sy) / den;
  const double icpt = (sy - slope * sx) / sw;
  if (!(slope < 0.0)) return std::nullopt;
  return ExpFit{std::exp(icpt), -1.0 / slope, n};
}

double poisson_expected_runs(int N, double q, int n) {
  if (n < 1 || n > N - 2) return 0.0;
  const double p = 1.0 - q;
  return (N - n - 1) * p * p * std::pow(q, n);
}

JamResult analyse_jams(const FlowSeries& f, const JamParams& p) {
  if (!(p.t0 > 0.0)) throw InputError("--t0: must be > 0 (s)");
  if (!(p.window_over_t0 > 0.0)) throw InputError("--window-over-t0: must be > 0");
  if (!(p.bin_over_t0 > 0.0)) throw InputError("--bin-over-t0: must be > 0");
  if (!(p.long_jam_over_t0 > 0.0)) throw InputError("--long-jam-over-t0: must be > 0");
  if (f.size() == 0) throw InputError(f.name + ": no flow windows in the analysed time range");
  JamResult r;
  r.params = p;
  const double wf = median_window(f);
  const double w_req = p.window_over_t0 * p.t0;
  const double ratio = w_req / wf;
  const int k = static_cast<int>(std::lround(ratio));
  if (k < 1 || std::fabs(ratio - k) > 1e-3 * std::max(1.0, ratio))
    throw InputError("--window-over-t0 " + g(p.window_over_t0) + " (" + g(w_req) +
                     " s) is not a multiple of " + f.name + "'s window of " + g(wf) + " s (" +
                     g(wf / p.t0) + " t0)");
  r.merge = k;
  // Merge k file windows into one analysis window.
  std::vector<double> ts, te, mass, cnt;
  for (size_t i = 0; i + k <= f.size(); i += k) {
    double m = 0, c = 0;
    for (int j = 0; j < k; ++j) {
      m += f.mass[i + j];
      if (f.has_count()) c += f.count[i + j];
    }
    ts.push_back(f.t_start[i]);
    te.push_back(f.t_end[i + k - 1]);
    mass.push_back(m);
    cnt.push_back(c);
  }
  const int N = static_cast<int>(ts.size());
  if (N == 0)
    throw InputError(f.name + ": fewer windows (" + std::to_string(f.size()) +
                     ") than one analysis window needs (" + std::to_string(k) + ")");
  r.n_windows = N;
  r.spread_time_s = te.back() - ts.front();
  r.window_s = r.spread_time_s / N;
  // Zero runs.
  for (int i = 0; i < N;) {
    if (mass[i] != 0.0) { ++i; continue; }
    int e = i;
    while (e + 1 < N && mass[e + 1] == 0.0) ++e;
    Jam j{ts[i], te[e] - ts[i], e - i + 1};
    r.n_zero_windows += j.windows;
    if (i == 0 || e == N - 1) r.censored.push_back(j);
    else r.jams.push_back(j);
    i = e + 1;
  }
  // Histogram (measured, complete jams only).
  const double b = p.bin_over_t0;
  int nbins = 0;
  for (const auto& j : r.jams) {
    const double d = j.duration_s / p.t0;
    r.max_duration_over_t0 = std::max(r.max_duration_over_t0, d);
    nbins = std::max(nbins, bin_of(d, b) + 1);
    if (d >= p.long_jam_over_t0 * (1.0 - 1e-9)) ++r.n_long;
  }
  // Poisson baseline.
  double rate;
  if (f.has_count()) {
    r.rate_method = "count";
    double total = 0;
    for (double c : cnt) total += c;
    rate = total / r.spread_time_s;
    r.q_empty = std::exp(-rate * r.window_s);
  } else {
    r.rate_method = "occupancy";
    r.q_empty = static_cast<double>(r.n_zero_windows) / N;
    rate = r.q_empty > 0.0 ? -std::log(r.q_empty) / r.window_s : std::numeric_limits<double>::infinity();
  }
  r.rate_per_s = rate;
  std::vector<double> base_by_n(N + 1, 0.0);
  for (int n = 1; n <= N - 2; ++n) {
    base_by_n[n] = poisson_expected_runs(N, r.q_empty, n);
    r.baseline_total += base_by_n[n];
    const double d = n * r.window_s / p.t0;
    if (d >= p.long_jam_over_t0 * (1.0 - 1e-9)) r.baseline_long += base_by_n[n];
    if (base_by_n[n] >= 1e-9) nbins = std::max(nbins, bin_of(d, b) + 1);
  }
  r.histogram.resize(nbins);
  r.baseline.resize(nbins);
  for (int i = 0; i < nbins; ++i) {
    r.histogram[i].lo_over_t0 = r.baseline[i].lo_over_t0 = i * b;
    r.histogram[i].hi_over_t0 = r.baseline[i].hi_over_t0 = (i + 1) * b;
  }
  for (const auto& j : r.jams) r.histogram[bin_of(j.duration_s / p.t0, b)].count += 1.0;
  for (int n = 1; n <= N - 2; ++n) {
    const int bi = bin_of(n * r.window_s / p.t0, b);
    if (bi < nbins) r.baseline[bi].count += base_by_n[n];
  }
  std::vector<double> xc, yh, wt;
  for (int i = 0; i < nbins; ++i) {
    r.histogram[i].hz = r.histogram[i].count / r.spread_time_s;
    r.baseline[i].hz = r.baseline[i].count / r.spread_time_s;
    xc.push_back(0.5 * (r.histogram[i].lo_over_t0 + r.histogram[i].hi_over_t0));
    yh.push_back(r.histogram[i].hz);
    wt.push_back(r.histogram[i].count);
  }
  r.exp_fit = fit_exponential(xc, yh, wt);
  return r;
}

nlohmann::json jams_json(const JamResult& r) {
  using nlohmann::json;
  const double t0 = r.params.t0;
  json j;
  j["t0"] = t0;
  j["window_s"] = r.window_s;
  j["window_over_t0"] = r.window_s / t0;
  j["merge"] = r.merge;
  j["n_windows"] = r.n_windows;
  j["n_zero_windows"] = r.n_zero_windows;
  j["spread_time_s"] = r.spread_time_s;
  auto jam_list = [&](const std::vector<Jam>& v) {
    json a = json::array();
    for (const auto& x : v)
      a.push_back({{"t_start", x.t_start}, {"duration_over_t0", x.duration_s / t0}, {"windows", x.windows}});
    return a;
  };
  j["jams"] = jam_list(r.jams);
  j["n_jams"] = r.jams.size();
  j["censored_jams"] = jam_list(r.censored);
  j["n_censored_jams"] = r.censored.size();
  j["max_duration_over_t0"] = r.max_duration_over_t0;
  auto bins = [](const std::vector<DurationBin>& v) {
    json a = json::array();
    for (const auto& b : v) a.push_back({{"lo_over_t0", b.lo_over_t0}, {"hi_over_t0", b.hi_over_t0}, {"hz", b.hz}});
    return a;
  };
  j["bin_over_t0"] = r.params.bin_over_t0;
  j["frequency_hz_by_duration"] = bins(r.histogram);
  if (r.exp_fit)
    j["exp_fit"] = {{"A_hz", r.exp_fit->A}, {"tau_over_t0", r.exp_fit->tau}, {"bins_fitted", r.exp_fit->points}};
  else
    j["exp_fit"] = nullptr;
  j["n_long_jams"] = r.n_long;
  j["long_jam_min_over_t0"] = r.params.long_jam_over_t0;
  json pb;
  pb["mean_rate_per_s"] = std::isfinite(r.rate_per_s) ? json(r.rate_per_s) : json(nullptr);
  pb["rate_method"] = r.rate_method;
  pb["q_empty_window"] = r.q_empty;
  pb["frequency_hz_by_duration"] = bins(r.baseline);
  json ex = json::array();
  for (size_t i = 0; i < r.histogram.size(); ++i)
    ex.push_back({{"lo_over_t0", r.histogram[i].lo_over_t0}, {"hi_over_t0", r.histogram[i].hi_over_t0},
                  {"hz", r.histogram[i].hz - r.baseline[i].hz}});
  pb["excess_hz_by_duration"] = ex;
  pb["expected_n_jams"] = r.baseline_total;
  pb["expected_n_long_jams"] = r.baseline_long;
  pb["excess_n_jams"] = static_cast<double>(r.jams.size()) - r.baseline_total;
  pb["excess_n_long_jams"] = r.n_long - r.baseline_long;
  j["poisson_baseline"] = pb;
  return j;
}

std::string jams_csv(const JamResult& r) {
  std::string s = "t_start,duration_s,duration_over_t0,windows,censored\n";
  auto add = [&](const Jam& j, bool c) {
    s += g(j.t_start) + "," + g(j.duration_s) + "," + g(j.duration_s / r.params.t0) + "," +
         std::to_string(j.windows) + "," + (c ? "1" : "0") + "\n";
  };
  for (const auto& j : r.jams) add(j, false);
  for (const auto& j : r.censored) add(j, true);
  return s;
}

std::string jam_histogram_csv(const JamResult& r) {
  std::string s = "lo_over_t0,hi_over_t0,count,hz,baseline_count,baseline_hz,excess_hz\n";
  for (size_t i = 0; i < r.histogram.size(); ++i) {
    const auto& h = r.histogram[i];
    const auto& b = r.baseline[i];
    s += g(h.lo_over_t0) + "," + g(h.hi_over_t0) + "," + g(h.count) + "," + g(h.hz) + "," + g(b.count) +
         "," + g(b.hz) + "," + g(h.hz - b.hz) + "\n";
  }
  return s;
}

}  // namespace spreadlab::analysis
