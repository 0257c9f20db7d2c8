// Observers of a spreading run: they read the State after a step and never write it.
//   FlowRecorder    - mass through the gap per window (A6): clumps whose centres cross the plane
//                     of the blade's front face below its edge, heap side -> wake side; each
//                     clump counts once, at its first crossing (a clump jiggling on the plane
//                     is not counted twice, and no window is negative).
//   WakeRecorder    - p_x(t) = sum(m u_x) / (m0 U) in the wake region behind the blade (A7).
//   ProfileRecorder - u_x/U in the "before blade" (A1) and "under blade" (A2) bins while the
//                     blade front is inside the analysed window.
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

// layer.csv-format rows (x,y,z,volume,id,class,d_v) of the clumps selected by `keep(c)`.
template <class Keep>
std::string clumps_csv(const Model& m, const State& s, Keep&& keep);
std::string layer_csv(const Model& m, const State& s);   // centres behind the blade's front face
std::string heap_csv(const Model& m, const State& s);    // centres ahead of the front face

}  // namespace spreadlab::record
