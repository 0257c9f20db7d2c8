// spreadlab scene show SCENE.toml [--set KEY=VALUE]... : the complete scene, every key with its
//   value and comment (the file's leading comment block kept) — how the presets are written.
// spreadlab scene keys : every key, its default and its documentation.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "app/commands.h"
#include "engine/scene/scene.h"
#include "engine/util/errors.h"

namespace spreadlab::app {
namespace {

std::string leading_comments(const std::string& path) {
  std::ifstream f(path);
  std::string line, out;
  while (std::getline(f, line)) {
    if (line.rfind("#", 0) != 0) break;
    out += line + "\n";
  }
  return out;
}

void add_scene(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scene", "scene files: show a complete scene, list the keys");
  cmd->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* show = cmd->add_subcommand("show", "print the complete scene (all keys, values, comments)");
  show->add_option("scene", *file, "scene file")->required();
  show->add_option("--set", *sets, "override a key, KEY=VALUE (repeatable)");
  show->callback([file, sets]() {
    scene::Scene s = scene::Scene::load(*file);
    for (const auto& kv : *sets) s.set(kv);
    std::string text = s.to_toml();
    const std::string head = leading_comments(*file);
    if (!head.empty()) text = head + text.substr(text.find('\n') + 1);
    std::fputs(text.c_str(), stdout);
  });
  CLI::App* keys = cmd->add_subcommand("keys", "list every scene key with its default and meaning");
  keys->callback([]() {
    const scene::Scene s;
    std::string t = s.to_toml();
    std::fputs(t.c_str(), stdout);
  });
}

const CommandRegistrar reg("scene", &add_scene);

}  // namespace
}  // namespace spreadlab::app
