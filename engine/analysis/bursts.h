// Analysis A7 of analysis.md: bursts in the wake (Fig. 17).
// wake.csv: header `t,px`, one row per sample, t (s) strictly increasing, px = sum(m u_x) /
// (m0 U) over the clumps in the wake region (assumed 10 D long behind the blade, up to 2 delta
// high; m0 the mass of a sphere of diameter D), computed by the recorder.
// A negative peak: the minimum of each maximal run of consecutive samples with px < threshold
// (default -1); one peak per excursion below the threshold.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace spreadlab::analysis {

struct WakeSeries {
  std::string name;
  std::vector<double> t, px;
  size_t size() const { return t.size(); }
};

WakeSeries parse_wake_csv(std::string_view text, const std::string& name);
WakeSeries read_wake_csv(const std::string& path);
WakeSeries restrict_wake(const WakeSeries& s, double t_from, double t_to);

struct BurstPeak {
  double t = 0.0, px = 0.0;
};

struct BurstResult {
  double threshold = -1.0;
  std::vector<BurstPeak> peaks;
  double duration_s = 0.0;   // series length
  double rate_hz = 0.0;      // peaks / duration
  double min_px = 0.0, mean_px = 0.0;
};

BurstResult analyse_bursts(const WakeSeries& s, double threshold = -1.0);
nlohmann::json bursts_json(const BurstResult& r, double t0);

// wake_detail.csv (written beside wake.csv): header `t,px_back,ux_min_over_U,clumps`, the part
// of p_x carried by the clumps moving backwards (u_x < 0), the fastest backward u_x / U and the
// number of clumps in the region. The net p_x can hide a burst under the layer that the blade
// still drags forward; the backward part cannot.
struct WakeDetail {
  std::string name;
  std::vector<double> t, px_back, ux_min_over_U, clumps;
  size_t size() const { return t.size(); }
};
WakeDetail parse_wake_detail_csv(std::string_view text, const std::string& name);
WakeDetail read_wake_detail_csv(const std::string& path);
WakeDetail restrict_wake_detail(const WakeDetail& d, double t_from, double t_to);

struct BackwardResult {
  BurstResult peaks;               // negative peaks of px_back below the threshold
  double ux_min_over_U = 0.0;      // the fastest backward clump of the series
  double share_faster_than_U = 0;  // share of samples with a clump moving back faster than U
  double mean_clumps = 0.0;
};
BackwardResult analyse_backward(const WakeDetail& d, double threshold = -1.0);
nlohmann::json backward_json(const BackwardResult& r, double t0);
std::string bursts_csv(const BurstResult& r);  // t,px of each peak

}  // namespace spreadlab::analysis
