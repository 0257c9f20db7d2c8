// The scene the gap tests diagnose: assets/scenes/ci.toml at the fast tier.
#pragma once
#include <string>

#include "engine/gap/simulator.h"
#include "engine/scene/scene.h"

inline spreadlab::scene::Scene fast_ci_scene() {
  spreadlab::scene::Scene s = spreadlab::scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml");
  spreadlab::gap::apply_fidelity(s, "fast");
  return s;
}
