#include "engine/analysis/heap_angle.h"

#include <cmath>

#include "engine/analysis/csv.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {

HeapAngleSeries parse_heap_angle_csv(std::string_view text, const std::string& name) {
  const CsvTable tab = parse_csv(text, name, {{"t", "angle_deg", "crest_over_D", "toe_over_D"}, {"bins"}, true});
  HeapAngleSeries s;
  s.name = name;
  s.t = tab.col("t");
  s.angle_deg = tab.col("angle_deg");
  s.crest_over_D = tab.col("crest_over_D");
  s.toe_over_D = tab.col("toe_over_D");
  for (size_t i = 0; i < s.size(); ++i) {
    if (!(s.angle_deg[i] > -90 && s.angle_deg[i] < 90))
      throw InputError(tab.where(i) + ": column angle_deg: " + std::to_string(s.angle_deg[i]) + " is not an angle in (-90, 90)");
    if (i > 0 && !(s.t[i] > s.t[i - 1])) throw InputError(tab.where(i) + ": column t: not increasing");
  }
  return s;
}

HeapAngleSeries read_heap_angle_csv(const std::string& path) { return parse_heap_angle_csv(read_text_file(path), path); }

HeapAngleSeries restrict_heap_angle(const HeapAngleSeries& s, double t_from, double t_to) {
  HeapAngleSeries r;
  r.name = s.name;
  for (size_t i = 0; i < s.size(); ++i)
    if (s.t[i] >= t_from && s.t[i] <= t_to) {
      r.t.push_back(s.t[i]);
      r.angle_deg.push_back(s.angle_deg[i]);
      r.crest_over_D.push_back(s.crest_over_D[i]);
      r.toe_over_D.push_back(s.toe_over_D[i]);
    }
  return r;
}

HeapAngleResult analyse_heap_angle(const HeapAngleSeries& s) {
  HeapAngleResult r;
  r.samples = s.size();
  if (r.samples == 0) return r;
  for (size_t i = 0; i < s.size(); ++i) {
    r.mean_deg += s.angle_deg[i];
    r.crest_over_D += s.crest_over_D[i];
    r.toe_over_D += s.toe_over_D[i];
  }
  const double n = static_cast<double>(r.samples);
  r.mean_deg /= n;
  r.crest_over_D /= n;
  r.toe_over_D /= n;
  double ss = 0;
  for (double a : s.angle_deg) ss += (a - r.mean_deg) * (a - r.mean_deg);
  r.sd_deg = r.samples > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  return r;
}

nlohmann::json heap_angle_json(const HeapAngleResult& r) {
  return {{"samples", r.samples}, {"mean_deg", r.mean_deg}, {"sd_deg", r.sd_deg},
          {"crest_over_D", r.crest_over_D}, {"toe_over_D", r.toe_over_D}};
}

}  // namespace spreadlab::analysis
