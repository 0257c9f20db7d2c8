// Analyses A4 (empty bins, Eq. 5), A5 (patch lengths and frequencies) and A9 (layer quality)
// of analysis.md, on a layer (layer_csv.h).
//
// Bins: dx = 2 D along x with stride D (bin k spans [x_from + k D, x_from + k D + 2 D), the bins
// lying wholly inside the window: nx = floor(L/D) - 1 for a window of L); across y, periodic
// over the width W, dy = 1.25 D with stride dy/2 (ny = round(W / (dy/2)), 16 for W = 10 D; bin j
// starts at j W/ny and wraps round). Each is a parameter. A clump belongs to every bin holding
// its centre (so to 2 x 2 bins with 50 % overlaps). A bin is empty when
//   sum(V) / (dx dy (delta - delta_c)) < 0.1.
// A legend at x-stride k: at least one y-bin at k is empty. A patch: a maximal run of consecutive
// legends; i legends make a patch of dx + (i - 1) stride = (i + 1) D. Patches touching either end
// of the window are counted (flagged touches_window_end: their true length may be longer).
// Frequency = N / t per length, t the spreading time of the window (default L / 0.08 m/s).
// A9: solid fraction per bin = sum(V) / (dx dy delta), mean and standard deviation over all
// bins; coverage = fraction of non-empty bins; mean height = mean z / D of the clumps whose
// centres lie in the window (z above the base tops, layer_csv.h).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/layer_csv.h"

namespace spreadlab::analysis {

struct PatchParams {
  double D = 45e-6;                  // m
  double gap_over_D = 0.0;           // delta / D, required, > critical_gap_over_D
  double critical_gap_over_D = 1.0;  // delta_c / D
  double width_over_D = 10.0;        // periodic width W / D
  std::optional<double> x_from_over_D, x_to_over_D;  // window; default: the clumps' x range
  std::optional<double> spread_time_s;               // default: window length / spread_speed
  double spread_speed = 0.08;        // m/s, only for the default spread time
  double dx_over_D = 2.0, stride_x_over_D = 1.0, dy_over_D = 1.25;
  double empty_threshold = 0.1;
};

struct Patch {
  int first_bin = 0;
  int legends = 0;
  double x_start_over_D = 0.0;
  double length_over_D = 0.0;
  bool touches_window_end = false;
};

struct PatchResult {
  PatchParams params;
  double x_from_over_D = 0.0, x_to_over_D = 0.0;
  int nx = 0, ny = 0;
  double stride_y_over_D = 0.0;
  std::vector<double> bin_volume;  // nx * ny, index k * ny + j (m^3)
  std::vector<char> empty;         // nx * ny
  std::vector<int> legend_bins;    // k of every legend
  std::vector<double> legends_x_over_D;
  std::vector<Patch> patches;
  double longest_over_D = 0.0, mean_length_over_D = 0.0;  // 0 when there is no patch
  double spread_time_s = 0.0;
  std::map<double, int> count_by_length;  // length/D -> number of patches
  double coverage = 0.0, solid_fraction_mean = 0.0, solid_fraction_std = 0.0;
  double deposited_volume_m3 = 0.0;  // clumps with centres in the window
  int clumps_in_window = 0;
  // A9: the mean height of those clumps' centres above the base's tops, over D (NaN when the
  // window holds none). Cohesion stacks the deposit into loose clusters that stand higher, where
  // rolling resistance leaves fewer clumps lying lower (docs/gap-diagnosis.md, session 17)
  double mean_height_over_D = 0.0;

  double bin_x_start_over_D(int k) const { return x_from_over_D + k * params.stride_x_over_D; }
  double bin_y_start_over_D(int j) const { return j * stride_y_over_D; }
  bool is_empty(int k, int j) const { return empty[static_cast<size_t>(k) * ny + j] != 0; }
};

// Throws InputError for bad parameters (gap at or below the critical gap, window shorter
// than one bin, non-positive D or width).
PatchResult analyse_patches(const Layer& layer, const PatchParams& p);

// "3.0" for 3, "2.5" for 2.5: the keys of frequency_hz_by_length.
std::string length_key(double length_over_D);

// patches.json as interfaces.md shows (plus extra keys: probability_by_length,
// solid_fraction_std, deposited_volume_m3, spread_time_s, window, touches_window_end).
nlohmann::json patches_json(const PatchResult& r);
// One row per patch: x_start_over_D,legends,length_over_D,touches_window_end
std::string patches_csv(const PatchResult& r);
// One row per length: length_over_D,count,frequency_hz,probability
std::string patch_lengths_csv(const PatchResult& r);

}  // namespace spreadlab::analysis
