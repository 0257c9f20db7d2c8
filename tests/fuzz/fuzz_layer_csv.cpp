// libFuzzer target: the layer.csv reader (parse_layer_csv). Any input must either parse or
// raise InputError; a parsed layer has equal-length, finite columns.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "engine/analysis/layer_csv.h"
#include "engine/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto l = spreadlab::analysis::parse_layer_csv(text, "fuzz-layer.csv");
    const size_t n = l.size();
    if (l.y.size() != n || l.z.size() != n || l.volume.size() != n) std::abort();
    if (!l.id.empty() && l.id.size() != n) std::abort();
    if (!l.cls.empty() && l.cls.size() != n) std::abort();
    if (!l.d_v.empty() && l.d_v.size() != n) std::abort();
    for (size_t i = 0; i < n; ++i)
      if (!std::isfinite(l.x[i]) || !std::isfinite(l.y[i]) || !std::isfinite(l.z[i]) || !std::isfinite(l.volume[i]))
        std::abort();
  } catch (const spreadlab::InputError&) {
  }
  return 0;
}
