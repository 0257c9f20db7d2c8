// libFuzzer target: the scene loader (Scene::parse) on arbitrary TOML text, then a --set of the
// first line. Any input must either load or raise InputError; anything else (another exception,
// a crash, a sanitizer report, a hang) is a bug. A loaded scene must write itself back
// (to_toml) and reload to the same values.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>

#include "engine/scene/scene.h"
#include "engine/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using spreadlab::scene::Scene;
  std::optional<Scene> sc;
  try {
    sc = Scene::parse(text, "fuzz.toml");
  } catch (const spreadlab::InputError&) {
  }
  if (sc) {  // what a loaded scene writes must load again, to the same text: any error aborts
    const std::string back = sc->to_toml();
    try {
      if (Scene::parse(back, "fuzz-roundtrip.toml").to_toml() != back) {
        std::fprintf(stderr, "scene round trip differs\n");
        std::abort();
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scene round trip fails: %s\n", e.what());
      std::abort();
    }
  }
  // The same text as a --set assignment (first line only).
  try {
    Scene sc;
    sc.set(text.substr(0, text.find('\n')));
  } catch (const spreadlab::InputError&) {
  }
  return 0;
}
