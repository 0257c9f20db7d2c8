#include <cstdio>

#include "engine/record/recorders.h"

namespace spreadlab::record {

template <class Keep>
std::string clumps_csv(const Model& m, const State& s, Keep&& keep) {
  std::string o = "x,y,z,volume,id,class,d_v\n";
  char buf[192];
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    if (!keep(c)) continue;
    const ClumpTemplate& t = m.types[static_cast<size_t>(s.clump_type[c])].shape;
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%zu,%d,%.9g\n", s.pos[c].x, s.pos[c].y, s.pos[c].z,
                  t.volume, c, t.size_class, t.d_v());
    o += buf;
  }
  return o;
}

std::string layer_csv(const Model& m, const State& s) {
  return clumps_csv(m, s, [&](size_t c) { return s.pos[c].x < s.blade.x_front; });
}

std::string heap_csv(const Model& m, const State& s) {
  return clumps_csv(m, s, [&](size_t c) { return s.pos[c].x >= s.blade.x_front; });
}

}  // namespace spreadlab::record
