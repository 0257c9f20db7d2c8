#include "app/commands.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace spreadlab::app {
namespace {
std::vector<std::pair<std::string, AddCommandFn>>& registry() {
  static std::vector<std::pair<std::string, AddCommandFn>> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, AddCommandFn add) {
  registry().emplace_back(name, add);
}

void add_all_commands(CLI::App& app) {
  auto r = registry();
  std::sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, add] : r) add(app);
}

}  // namespace spreadlab::app
