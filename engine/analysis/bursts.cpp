#include "engine/analysis/bursts.h"

#include <algorithm>
#include <cstdio>

#include "engine/analysis/csv.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// InputError naming the row of the first sample not after the one before it.
void require_increasing_time(const CsvTable& table, const std::vector<double>& t) {
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError(table.where(i) + ": column t: not after the previous sample (" + g(t[i]) + " <= " + g(t[i - 1]) + ")");
}
}  // namespace

WakeSeries parse_wake_csv(std::string_view text, const std::string& name) {
  CsvTable t = parse_csv(text, name, CsvSpec{{"t", "px"}, {}, false});
  WakeSeries s;
  s.name = name;
  s.t = t.col("t");
  s.px = t.col("px");
  require_increasing_time(t, s.t);
  return s;
}

WakeSeries read_wake_csv(const std::string& path) { return parse_wake_csv(read_text_file(path), path); }

WakeSeries restrict_wake(const WakeSeries& s, double t_from, double t_to) {
  WakeSeries r;
  r.name = s.name;
  for (size_t i = 0; i < s.size(); ++i)
    if (s.t[i] >= t_from && s.t[i] <= t_to) r.t.push_back(s.t[i]), r.px.push_back(s.px[i]);
  return r;
}

BurstResult analyse_bursts(const WakeSeries& s, double threshold) {
  BurstResult r;
  r.threshold = threshold;
  if (s.size() == 0) return r;
  r.duration_s = s.t.back() - s.t.front();
  r.min_px = s.px[0];
  double sum = 0;
  for (size_t i = 0; i < s.size();) {
    sum += s.px[i];
    r.min_px = std::min(r.min_px, s.px[i]);
    if (!(s.px[i] < threshold)) { ++i; continue; }
    BurstPeak pk{s.t[i], s.px[i]};
    size_t e = i + 1;
    while (e < s.size() && s.px[e] < threshold) {
      sum += s.px[e];
      r.min_px = std::min(r.min_px, s.px[e]);
      if (s.px[e] < pk.px) pk = {s.t[e], s.px[e]};
      ++e;
    }
    r.peaks.push_back(pk);
    i = e;
  }
  r.mean_px = sum / s.size();
  r.rate_hz = r.duration_s > 0 ? r.peaks.size() / r.duration_s : 0.0;
  return r;
}

WakeDetail parse_wake_detail_csv(std::string_view text, const std::string& name) {
  CsvTable t = parse_csv(text, name, CsvSpec{{"t", "px_back", "ux_min_over_U", "clumps"}, {}, false});
  WakeDetail d;
  d.name = name;
  d.t = t.col("t");
  d.px_back = t.col("px_back");
  d.ux_min_over_U = t.col("ux_min_over_U");
  d.clumps = t.col("clumps");
  require_increasing_time(t, d.t);
  for (size_t i = 0; i < d.size(); ++i) {
    if (d.px_back[i] > 0) throw InputError(t.where(i) + ": column px_back: " + g(d.px_back[i]) + " > 0 (a backward sum)");
    if (d.ux_min_over_U[i] > 0) throw InputError(t.where(i) + ": column ux_min_over_U: " + g(d.ux_min_over_U[i]) + " > 0");
    if (d.clumps[i] < 0) throw InputError(t.where(i) + ": column clumps: negative");
  }
  return d;
}

WakeDetail read_wake_detail_csv(const std::string& path) { return parse_wake_detail_csv(read_text_file(path), path); }

WakeDetail restrict_wake_detail(const WakeDetail& d, double t_from, double t_to) {
  WakeDetail r;
  r.name = d.name;
  for (size_t i = 0; i < d.size(); ++i)
    if (d.t[i] >= t_from && d.t[i] <= t_to) {
      r.t.push_back(d.t[i]);
      r.px_back.push_back(d.px_back[i]);
      r.ux_min_over_U.push_back(d.ux_min_over_U[i]);
      r.clumps.push_back(d.clumps[i]);
    }
  return r;
}

BackwardResult analyse_backward(const WakeDetail& d, double threshold) {
  BackwardResult r;
  WakeSeries back{d.name, d.t, d.px_back};
  r.peaks = analyse_bursts(back, threshold);
  if (d.size() == 0) return r;
  size_t fast = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    r.ux_min_over_U = std::min(r.ux_min_over_U, d.ux_min_over_U[i]);
    fast += d.ux_min_over_U[i] < -1.0;
    r.mean_clumps += d.clumps[i];
  }
  r.share_faster_than_U = static_cast<double>(fast) / d.size();
  r.mean_clumps /= d.size();
  return r;
}

nlohmann::json backward_json(const BackwardResult& r, double t0) {
  nlohmann::json j = bursts_json(r.peaks, t0);
  j["ux_min_over_U"] = r.ux_min_over_U;
  j["share_of_samples_with_a_clump_back_faster_than_U"] = r.share_faster_than_U;
  j["mean_clumps"] = r.mean_clumps;
  return j;
}

nlohmann::json bursts_json(const BurstResult& r, double t0) {
  nlohmann::json pk = nlohmann::json::array();
  for (const auto& p : r.peaks) pk.push_back({{"t", p.t}, {"px", p.px}});
  return {{"threshold", r.threshold}, {"n_peaks", r.peaks.size()}, {"peaks", pk},
          {"duration_s", r.duration_s}, {"rate_hz", r.rate_hz},
          {"peaks_per_t0", t0 > 0 ? r.rate_hz * t0 : 0.0}, {"min_px", r.min_px}, {"mean_px", r.mean_px}};
}

std::string bursts_csv(const BurstResult& r) {
  std::string s = "t,px\n";
  for (const auto& p : r.peaks) s += g(p.t) + "," + g(p.px) + "\n";
  return s;
}

}  // namespace spreadlab::analysis
