#include "engine/analysis/layer_csv.h"

#include <cmath>
#include <cstdio>

#include "engine/analysis/csv.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
// Shortest form that shows small SI values (std::to_string prints 9e-14 as "0.000000").
std::string fmt_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

Layer parse_layer_csv(std::string_view text, const std::string& name) {
  CsvSpec spec{{"x", "y", "z", "volume"}, {"id", "class", "d_v"}, true};
  CsvTable t = parse_csv(text, name, spec);
  Layer l;
  l.name = name;
  l.x = t.col("x");
  l.y = t.col("y");
  l.z = t.col("z");
  l.volume = t.col("volume");
  if (t.has("id")) l.id = t.col("id");
  if (t.has("class")) l.cls = t.col("class");
  if (t.has("d_v")) l.d_v = t.col("d_v");
  for (size_t i = 0; i < t.rows(); ++i) {
    if (!(l.volume[i] > 0.0))
      throw InputError(t.where(i) + ": column volume: must be > 0 (m^3), got " +
                       fmt_num(l.volume[i]));
    if (l.has_d_v() && !(l.d_v[i] > 0.0))
      throw InputError(t.where(i) + ": column d_v: must be > 0 (m)");
    if (l.has_class() && l.cls[i] != std::floor(l.cls[i]))
      throw InputError(t.where(i) + ": column class: must be an integer label");
  }
  return l;
}

Layer read_layer_csv(const std::string& path) {
  return parse_layer_csv(read_text_file(path), path);
}

}  // namespace spreadlab::analysis
