// Observers of a spreading run: they read the State after a step and never write it.
//   FlowRecorder    - mass through the gap per window (A6): clumps whose centres cross the plane
//                     of the blade's front face below its edge, heap side -> wake side; each
//                     clump counts once, at its first crossing (a clump jiggling on the plane
//                     is not counted twice, and no window is negative).
//   WakeRecorder    - p_x(t) = sum(m u_x) / (m0 U) in the wake region behind the blade (A7).
//   ProfileRecorder - u_x/U in the "before blade" (A1) and "under blade" (A2) bins while the
//                     blade front is inside the analysed window.
//   HeapRecorder    - the dynamic angle of the heap's free surface before the blade (A10).
// Each can save and load its accumulators (checkpoints) as bytes.
#pragma once
#include <string>
#include <vector>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/scene/spreading_case.h"

namespace spreadlab::record {

class FlowRecorder {
 public:
  void begin(const Model& m, const State& s, double window_s);
  void sample(const Model& m, const State& s);
  std::string csv(double t_end) const;  // header t_start,t_end,mass,count
  double total_mass() const;
  void save(std::string& out) const;
  void load(const std::string& in, size_t& pos, const std::string& origin);

  double t_begin = 0, window = 0;
  std::vector<double> mass;      // kg per window
  std::vector<int32_t> count;    // clumps per window
  std::vector<double> prev_rel;  // m, x - x_front of every clump at the last sample
  std::vector<uint8_t> crossed;  // 1 once a clump has been counted
};

class WakeRecorder {
 public:
  void sample(const Model& m, const State& s, const scene::CaseParams& c, double wake_length,
              double wake_height);
  std::string csv() const;         // header t,px
  std::string detail_csv() const;  // header t,px_back,ux_min_over_U,clumps
  void save(std::string& out) const;
  void load(const std::string& in, size_t& pos, const std::string& origin);

  // One entry per sample (sample() writes them), over the clumps in the wake region:
  std::vector<double> t;              // s, the sample time
  std::vector<double> px;             // 1, sum(m u_x) / (m0 U): the A7 series
  std::vector<double> px_back;        // 1, the same sum over the clumps moving backwards (u_x < 0)
  std::vector<double> ux_min_over_U;  // 1, the most negative u_x / U (0 when none is negative)
  std::vector<double> clumps;         // 1, how many clumps the region holds
};

class ProfileRecorder {
 public:
  void sample(const Model& m, const State& s, const scene::CaseParams& c);
  // profile_before.csv: H_over_D,ux_over_U,samples; profile_under.csv: l_over_D,ux_over_U,samples
  std::string before_csv(const scene::CaseParams& c) const;
  std::string under_csv(const scene::CaseParams& c) const;
  void save(std::string& out) const;
  void load(const std::string& in, size_t& pos, const std::string& origin);

  static constexpr int kBefore = 11, kUnder = 20;
  double before_sum[kBefore] = {}, before_n[kBefore] = {};
  double under_sum[kUnder] = {}, under_n[kUnder] = {};
  int64_t samples = 0;
  double t_first = -1, t_last = -1;  // s, the sampled part of the run (the analysed window)
};

// The heap's surface before the blade, at each wake sample: the clumps ahead of the front face
// binned by distance from it (bins of D/2), the surface of a bin the highest clump top in it
// (centre z + d_v / 2), the crest the highest bin; the angle is that of the least-squares line
// through the bins beyond the crest whose surface lies between 20 % and 80 % of the crest
// height, up to the first empty bin (the toe), as angle-of-repose measurements fit the straight
// middle of the slope and leave out the rounded crest and toe. No angle (NaN) when fewer than
// kMinBins bins (2 D of slope) qualify: a line through 3 bins of a mound a few D wide is noise.
class HeapRecorder {
 public:
  void sample(const Model& m, const State& s, const scene::CaseParams& c);
  std::string csv() const;  // header t,angle_deg,crest_over_D,toe_over_D,bins; samples with a slope
  void save(std::string& out) const;
  void load(const std::string& in, size_t& pos, const std::string& origin);

  static constexpr int kBins = 400;     // of D/2: 200 D ahead of the blade at most
  static constexpr int kMinBins = 4;
  std::vector<double> t;                // s, the sample time
  std::vector<double> angle_deg;        // degrees, the fitted slope (NaN: no slope to fit)
  std::vector<double> crest_over_D;     // 1, the crest height over D
  std::vector<double> toe_over_D;       // 1, the distance of the toe from the front face over D
  std::vector<double> bins;             // 1, how many bins the fit used
};

// layer.csv-format rows (x,y,z,volume,id,class,d_v) of the clumps selected by `keep(c)`.
template <class Keep>
std::string clumps_csv(const Model& m, const State& s, Keep&& keep);
std::string layer_csv(const Model& m, const State& s);   // centres behind the blade's front face
std::string heap_csv(const Model& m, const State& s);    // centres ahead of the front face

}  // namespace spreadlab::record
