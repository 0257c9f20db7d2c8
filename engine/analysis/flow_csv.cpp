#include "engine/analysis/flow_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/analysis/csv.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
}  // namespace

double median_window(const FlowSeries& s) {
  if (s.size() == 0) return 0.0;
  std::vector<double> w(s.size());
  for (size_t i = 0; i < s.size(); ++i) w[i] = s.t_end[i] - s.t_start[i];
  std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
  return w[w.size() / 2];
}

FlowSeries parse_flow_csv(std::string_view text, const std::string& name) {
  CsvSpec spec{{"t_start", "t_end", "mass"}, {"count"}, false};
  CsvTable t = parse_csv(text, name, spec);
  FlowSeries s;
  s.name = name;
  s.t_start = t.col("t_start");
  s.t_end = t.col("t_end");
  s.mass = t.col("mass");
  if (t.has("count")) s.count = t.col("count");
  for (size_t i = 0; i < s.size(); ++i) {
    if (!(s.t_end[i] > s.t_start[i]))
      throw InputError(t.where(i) + ": t_end " + num(s.t_end[i]) + " is not after t_start " +
                       num(s.t_start[i]));
    if (s.mass[i] < 0.0)
      throw InputError(t.where(i) + ": column mass: negative (" + num(s.mass[i]) +
                       " kg); the flow counts heap-to-wake crossings only");
    if (s.has_count() && (s.count[i] < 0.0 || s.count[i] != std::floor(s.count[i])))
      throw InputError(t.where(i) + ": column count: must be a non-negative integer");
  }
  const double tol = 1e-3 * median_window(s);
  for (size_t i = 1; i < s.size(); ++i) {
    double d = s.t_start[i] - s.t_end[i - 1];
    if (s.t_start[i] < s.t_start[i - 1])
      throw InputError(t.where(i) + ": window out of order (t_start " + num(s.t_start[i]) +
                       " before the previous row's " + num(s.t_start[i - 1]) + ")");
    if (d < -tol)
      throw InputError(t.where(i) + ": window overlaps the previous one (t_start " +
                       num(s.t_start[i]) + " < previous t_end " + num(s.t_end[i - 1]) + ")");
    if (d > tol)
      throw InputError(t.where(i) + ": hole of " + num(d) +
                       " s before this window (windows must be consecutive)");
  }
  return s;
}

FlowSeries read_flow_csv(const std::string& path) {
  return parse_flow_csv(read_text_file(path), path);
}

FlowSeries restrict_flow(const FlowSeries& s, double t_from, double t_to) {
  FlowSeries r;
  r.name = s.name;
  const double tol = 1e-3 * median_window(s);
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.t_start[i] >= t_from - tol && s.t_end[i] <= t_to + tol) {
      r.t_start.push_back(s.t_start[i]);
      r.t_end.push_back(s.t_end[i]);
      r.mass.push_back(s.mass[i]);
      if (s.has_count()) r.count.push_back(s.count[i]);
    }
  }
  return r;
}

}  // namespace spreadlab::analysis
