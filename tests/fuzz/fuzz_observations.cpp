// libFuzzer target: the observation reader of the sim-to-real diagnosis (engine/gap,
// parse_observations) on arbitrary JSON text, the way read_observations takes a file: invalid
// JSON or bad content must be an error (InputError / nlohmann parse_error), never a crash or a
// sanitizer report. Accepted observations must have a positive, finite sigma.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/gap/observations.h"
#include "engine/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    const auto o = spreadlab::gap::parse_observations(j, "fuzz-observations.json");
    for (const auto& ob : o.items)
      if (!(ob.sigma > 0) || !std::isfinite(ob.sigma) || !std::isfinite(ob.value)) std::abort();
    (void)spreadlab::gap::to_json(o).dump();
  } catch (const spreadlab::InputError&) {
  }
  return 0;
}
