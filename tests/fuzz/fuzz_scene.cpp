// libFuzzer target: the scene loader (Scene::parse) on arbitrary TOML text, then a --set of the
// first line. Any input must either load or raise InputError; anything else (another exception,
// a crash, a sanitizer report, a hang) is a bug. A loaded scene must write itself back
// (to_toml) and reload to the same values.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/scene/scene.h"
#include "engine/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using spreadlab::scene::Scene;
  try {
    Scene sc = Scene::parse(text, "fuzz.toml");
    const std::string back = sc.to_toml();
    Scene again = Scene::parse(back, "fuzz-roundtrip.toml");
    if (again.to_toml() != back) {
      std::fprintf(stderr, "scene round trip differs\n");
      std::abort();
    }
  } catch (const spreadlab::InputError&) {
  }
  // The same text as a --set assignment (first line only).
  try {
    Scene sc;
    sc.set(text.substr(0, text.find('\n')));
  } catch (const spreadlab::InputError&) {
  }
  return 0;
}
