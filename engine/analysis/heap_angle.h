// A10: the dynamic angle of the heap before the blade (gap-diagnosis.md's heap_angle_deg), from
// heap_angle.csv (t,angle_deg,crest_over_D,toe_over_D,bins; one row per sample with a slope,
// written by the heap recorder). Averaged over the samples in the analysed window.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace spreadlab::analysis {

struct HeapAngleSeries {
  std::string name;
  std::vector<double> t, angle_deg, crest_over_D, toe_over_D;
  size_t size() const { return t.size(); }
};

HeapAngleSeries parse_heap_angle_csv(std::string_view text, const std::string& name);
HeapAngleSeries read_heap_angle_csv(const std::string& path);
HeapAngleSeries restrict_heap_angle(const HeapAngleSeries& s, double t_from, double t_to);

struct HeapAngleResult {
  size_t samples = 0;
  double mean_deg = 0, sd_deg = 0;         // over the samples
  double crest_over_D = 0, toe_over_D = 0;  // means
};
HeapAngleResult analyse_heap_angle(const HeapAngleSeries& s);
nlohmann::json heap_angle_json(const HeapAngleResult& r);

}  // namespace spreadlab::analysis
