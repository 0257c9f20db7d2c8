// Analysis A8 of analysis.md: size-class make-up (number and volume) of the laid layer against
// the initial heap and the heap left before the blade (section 4.2).
// Inputs in the layer format (layer_csv.h): layer.csv (only the clumps in the analysed window),
// heap.csv (the heap before the blade at the end), heap_initial.csv (the heap at the start).
// Size class: the `class` column when the file has it; else bins of the volume-equivalent
// diameter d_v (the `d_v` column, or (6 V / pi)^(1/3)) of class_width (default 10 um), labelled
// by their lower edge in um.
#pragma once
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/layer_csv.h"

namespace spreadlab::analysis {

struct ClassShare {
  double n = 0, volume = 0;
  double number_fraction = 0, volume_fraction = 0;
};

struct Composition {
  std::string label;            // "layer", "heap", "heap_initial"
  std::string class_basis;      // "class" or "d_v_bins_um"
  std::map<double, ClassShare> classes;
  double n_total = 0, volume_total = 0;
  double mean_d_v = 0;          // volume-weighted mean d_v (m)
};

// x window in m (clumps with x in [x_from, x_to]); pass -inf/+inf for all.
Composition composition(const Layer& l, const std::string& label, double class_width_m = 10e-6,
                        double x_from = -1e300, double x_to = 1e300);

// {"layer": {...}, "heap": {...}, ..., "volume_fraction_ratio_layer_over_heap": {class: r}}
nlohmann::json segregation_json(const std::vector<Composition>& parts);
// set,class,n,volume,number_fraction,volume_fraction
std::string segregation_csv(const std::vector<Composition>& parts);

}  // namespace spreadlab::analysis
