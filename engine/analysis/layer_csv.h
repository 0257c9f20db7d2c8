// layer.csv (and heap.csv, heap_initial.csv: same format): the clumps of a laid layer.
// Header `x,y,z,volume`, then optional columns `id,class,d_v` (any order, other columns
// ignored); one row per clump; SI units (m, m^3). x along the spreading direction, y across
// (periodic), z above the base tops, volume > 0, d_v the volume-equivalent diameter (m),
// class an integer size-class label.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace spreadlab::analysis {

struct Layer {
  std::string name;                  // file name for messages
  std::vector<double> x, y, z, volume;
  std::vector<double> id, cls, d_v;  // empty when the column is absent
  size_t size() const { return x.size(); }
  bool has_class() const { return !cls.empty(); }
  bool has_d_v() const { return !d_v.empty(); }
};

// Parses a layer file's text; a header-only file is a valid empty layer.
Layer parse_layer_csv(std::string_view text, const std::string& name);
Layer read_layer_csv(const std::string& path);

}  // namespace spreadlab::analysis
