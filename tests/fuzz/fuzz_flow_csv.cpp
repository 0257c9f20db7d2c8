// libFuzzer target: the flow.csv reader (parse_flow_csv) and the helpers the jam analysis runs
// on its result (median_window, restrict_flow). Any input must either parse or raise InputError;
// a parsed series has ordered windows (t_end > t_start) and non-negative masses.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "engine/analysis/flow_csv.h"
#include "engine/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto s = spreadlab::analysis::parse_flow_csv(text, "fuzz-flow.csv");
    const size_t n = s.size();
    if (s.t_end.size() != n || s.mass.size() != n) std::abort();
    if (!s.count.empty() && s.count.size() != n) std::abort();
    for (size_t i = 0; i < n; ++i)
      if (!(s.t_end[i] > s.t_start[i]) || !(s.mass[i] >= 0)) std::abort();
    const double w = spreadlab::analysis::median_window(s);
    if (n > 0 && !(w > 0)) std::abort();
    if (n > 0) (void)spreadlab::analysis::restrict_flow(s, s.t_start[0], s.t_end[n - 1]);
  } catch (const spreadlab::InputError&) {
  }
  return 0;
}
