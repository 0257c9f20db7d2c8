#include "engine/analysis/outputs.h"

#include "engine/util/atomic_file.h"

namespace spreadlab::analysis {

std::vector<std::string> OutputSet::write(const std::string& dir) const {
  make_dirs(dir);
  std::vector<std::string> paths;
  for (const auto& f : files) {
    const std::string p = dir + "/" + f.name;
    write_file_atomic(p, f.bytes);
    paths.push_back(p);
  }
  return paths;
}

}  // namespace spreadlab::analysis
