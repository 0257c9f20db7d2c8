#include "engine/gap/bed_waves.h"

#include <set>

namespace spreadlab::gap {

std::vector<std::vector<size_t>> bed_waves(const std::vector<std::string>& keys, const std::vector<bool>& cached) {
  std::vector<size_t> first, later;
  std::set<std::string> pouring;
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].empty() || (i < cached.size() && cached[i]) || pouring.insert(keys[i]).second)
      first.push_back(i);
    else
      later.push_back(i);
  }
  std::vector<std::vector<size_t>> w;
  if (!first.empty()) w.push_back(first);
  if (!later.empty()) w.push_back(later);
  return w;
}

}  // namespace spreadlab::gap
