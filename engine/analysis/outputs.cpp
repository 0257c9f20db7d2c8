#include "engine/analysis/outputs.h"

#include "engine/util/atomic_file.h"

namespace spreadlab::analysis {

std::vector<std::string> OutputSet::write(const std::string& dir) const {
  make_dirs(dir);
  std::vector<std::string> paths;
  for (const auto& f : files) {
    const std::string p = dir + "/" + f.name;
    if (const size_t slash = f.name.rfind('/'); slash != std::string::npos) make_dirs(dir + "/" + f.name.substr(0, slash));
    write_file_atomic(p, f.bytes);
    paths.push_back(p);
  }
  return paths;
}

}  // namespace spreadlab::analysis
