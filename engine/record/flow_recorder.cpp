#include <cmath>
#include <cstdio>

#include "engine/core/state_io.h"
#include "engine/record/recorders.h"
#include "engine/record/bytes.h"

namespace spreadlab::record {

void FlowRecorder::begin(const Model&, const State& s, double window_s) {
  t_begin = s.time;
  window = window_s;
  mass.clear();
  count.clear();
  crossed.assign(s.n_clumps(), 0);
  prev_rel.resize(s.n_clumps());
  for (size_t c = 0; c < s.n_clumps(); ++c) prev_rel[c] = s.pos[c].x - s.blade.x_front;
}

void FlowRecorder::sample(const Model& m, const State& s) {
  const long w = static_cast<long>(std::floor((s.time - t_begin) / window));
  if (w < 0) return;
  if (mass.size() <= static_cast<size_t>(w)) {
    mass.resize(static_cast<size_t>(w) + 1, 0.0);
    count.resize(static_cast<size_t>(w) + 1, 0);
  }
  const double zedge = s.blade.z_edge;
  double dm = 0;
  int32_t dn = 0;
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    const double rel = s.pos[c].x - s.blade.x_front;
    const double before = prev_rel[c];
    prev_rel[c] = rel;
    if (crossed[c] || s.pos[c].z >= zedge) continue;
    if (before > 0 && rel <= 0) {  // heap -> wake, first time
      crossed[c] = 1;
      dm += m.types[static_cast<size_t>(s.clump_type[c])].mass;
      ++dn;
    }
  }
  mass[static_cast<size_t>(w)] += dm;
  count[static_cast<size_t>(w)] += dn;
}

double FlowRecorder::total_mass() const {
  double t = 0;
  for (double x : mass) t += x;
  return t;
}

std::string FlowRecorder::csv(double t_end) const {
  std::string o = "t_start,t_end,mass,count\n";
  char buf[128];
  const size_t n = static_cast<size_t>(std::floor((t_end - t_begin) / window + 1e-9));
  for (size_t i = 0; i < std::max(n, mass.size()); ++i) {
    std::snprintf(buf, sizeof buf, "%.10g,%.10g,%.10g,%d\n", t_begin + i * window, t_begin + (i + 1) * window,
                  i < mass.size() ? mass[i] : 0.0, i < count.size() ? count[i] : 0);
    o += buf;
  }
  return o;
}

void FlowRecorder::save(std::string& out) const {
  put_pod(out, t_begin);
  put_pod(out, window);
  put_vector(out, mass);
  put_vector(out, count);
  put_vector(out, prev_rel);
  put_vector(out, crossed);
}

void FlowRecorder::load(const std::string& in, size_t& pos, const std::string& origin) {
  get_pod(in, pos, t_begin, origin);
  get_pod(in, pos, window, origin);
  get_vector(in, pos, mass, origin);
  get_vector(in, pos, count, origin);
  get_vector(in, pos, prev_rel, origin);
  get_vector(in, pos, crossed, origin);
}

}  // namespace spreadlab::record
