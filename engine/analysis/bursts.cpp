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
}  // namespace

WakeSeries parse_wake_csv(std::string_view text, const std::string& name) {
  CsvTable t = parse_csv(text, name, CsvSpec{{"t", "px"}, {}, false});
  WakeSeries s;
  s.name = name;
  s.t = t.col("t");
  s.px = t.col("px");
  for (size_t i = 1; i < s.size(); ++i)
    if (!(s.t[i] > s.t[i - 1]))
      throw InputError(t.where(i) + ": column t: not after the previous sample (" + g(s.t[i]) +
                       " <= " + g(s.t[i - 1]) + ")");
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
