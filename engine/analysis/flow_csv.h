// flow.csv: mass flow through the gap per sampling window (analysis A6).
// Header `t_start,t_end,mass`, optional `count` (number of clumps that crossed in the window;
// when present the Poisson baseline uses its mean rate); one row per window, consecutive, SI
// (s, s, kg). Checks: t_end > t_start, mass >= 0, count >= 0, windows in time order with no
// overlap and no hole (tolerance 0.1 % of the median window length); else an InputError
// naming the file and line.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace spreadlab::analysis {

struct FlowSeries {
  std::string name;
  std::vector<double> t_start, t_end, mass;
  std::vector<double> count;  // empty when absent
  size_t size() const { return t_start.size(); }
  bool has_count() const { return !count.empty(); }
};

FlowSeries parse_flow_csv(std::string_view text, const std::string& name);
FlowSeries read_flow_csv(const std::string& path);

// The windows lying wholly inside [t_from, t_to] (the analysed part of the run).
FlowSeries restrict_flow(const FlowSeries& s, double t_from, double t_to);

// Median window length (s); 0 for an empty series.
double median_window(const FlowSeries& s);

}  // namespace spreadlab::analysis
