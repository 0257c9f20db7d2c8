#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/record/bytes.h"
#include "engine/record/recorders.h"

namespace spreadlab::record {

void WakeRecorder::sample(const Model& m, const State& s, const scene::CaseParams& c, double wake_length,
                          double wake_height) {
  const double x1 = s.blade.x_front - m.blade.thickness, x0 = x1 - wake_length;
  // The backward part is kept apart because the net sum can hide a burst: a clump flying back
  // at -U weighs -1 in p_x, and the layer still dragged forward just behind the blade adds to it.
  double p = 0, back = 0, umin = 0;
  size_t n = 0;
  for (size_t k = 0; k < s.n_clumps(); ++k) {
    const Vec3& x = s.pos[k];
    if (x.x < x0 || x.x >= x1 || x.z >= wake_height) continue;
    const double pk = m.types[static_cast<size_t>(s.clump_type[k])].mass * s.vel[k].x;
    p += pk;
    if (pk < 0) back += pk;
    umin = std::min(umin, s.vel[k].x);
    ++n;
  }
  t.push_back(s.time);
  px.push_back(p / (c.m0 * c.U));
  px_back.push_back(back / (c.m0 * c.U));
  ux_min_over_U.push_back(umin / c.U);
  clumps.push_back(static_cast<double>(n));
}

std::string WakeRecorder::csv() const {
  std::string o = "t,px\n";
  char buf[96];
  for (size_t i = 0; i < t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.10g,%.10g\n", t[i], px[i]);
    o += buf;
  }
  return o;
}

std::string WakeRecorder::detail_csv() const {
  std::string o = "t,px_back,ux_min_over_U,clumps\n";
  char buf[128];
  for (size_t i = 0; i < t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.10g,%.10g,%.10g,%.0f\n", t[i], px_back[i], ux_min_over_U[i], clumps[i]);
    o += buf;
  }
  return o;
}

void WakeRecorder::save(std::string& out) const {
  for (const auto* v : {&t, &px, &px_back, &ux_min_over_U, &clumps}) put_vector(out, *v);
}
void WakeRecorder::load(const std::string& in, size_t& pos, const std::string& origin) {
  for (auto* v : {&t, &px, &px_back, &ux_min_over_U, &clumps}) get_vector(in, pos, *v, origin);
}

void ProfileRecorder::sample(const Model&, const State& s, const scene::CaseParams& c) {
  const double xf = s.blade.x_front;
  if (xf < c.x_window_from || xf > c.x_window_to) return;
  if (t_first < 0) t_first = s.time;
  t_last = s.time;
  ++samples;
  const double D = c.D, gap = s.blade.z_edge;
  for (size_t k = 0; k < s.n_clumps(); ++k) {
    const Vec3& x = s.pos[k];
    const double ux = s.vel[k].x / c.U;
    const double l = x.x - xf;
    // A1: in front of the face, 6 D long, bins of height D centred at 0.5 D .. 5.5 D
    if (l >= 0 && l < 6 * D && x.z >= 0 && x.z < 6 * D) {
      for (int b = 0; b < kBefore; ++b) {
        const double H = 0.5 * D * (b + 1);
        if (std::abs(x.z - H) < 0.5 * D) {
          before_sum[b] += ux;
          before_n[b] += 1;
        }
      }
    }
    // A2: height 0..gap, l in [-20 D, 20 D), 20 bins of 2 D
    if (x.z >= 0 && x.z < gap && l >= -20 * D && l < 20 * D) {
      const int b = static_cast<int>(std::floor((l + 20 * D) / (2 * D)));
      if (b >= 0 && b < kUnder) {
        under_sum[b] += ux;
        under_n[b] += 1;
      }
    }
  }
}

std::string ProfileRecorder::before_csv(const scene::CaseParams&) const {
  std::string o = "H_over_D,ux_over_U,samples\n";
  char buf[96];
  for (int b = 0; b < kBefore; ++b) {
    std::snprintf(buf, sizeof buf, "%.3f,%.10g,%.0f\n", 0.5 * (b + 1),
                  before_n[b] > 0 ? before_sum[b] / before_n[b] : 0.0, before_n[b]);
    o += buf;
  }
  return o;
}

std::string ProfileRecorder::under_csv(const scene::CaseParams&) const {
  std::string o = "l_over_D,ux_over_U,samples\n";
  char buf[96];
  for (int b = 0; b < kUnder; ++b) {
    std::snprintf(buf, sizeof buf, "%.3f,%.10g,%.0f\n", -20.0 + 2.0 * b + 1.0,
                  under_n[b] > 0 ? under_sum[b] / under_n[b] : 0.0, under_n[b]);
    o += buf;
  }
  return o;
}

void ProfileRecorder::save(std::string& out) const {
  put_pod(out, before_sum);
  put_pod(out, before_n);
  put_pod(out, under_sum);
  put_pod(out, under_n);
  put_pod(out, samples);
  put_pod(out, t_first);
  put_pod(out, t_last);
}
void ProfileRecorder::load(const std::string& in, size_t& pos, const std::string& origin) {
  get_pod(in, pos, before_sum, origin);
  get_pod(in, pos, before_n, origin);
  get_pod(in, pos, under_sum, origin);
  get_pod(in, pos, under_n, origin);
  get_pod(in, pos, samples, origin);
  get_pod(in, pos, t_first, origin);
  get_pod(in, pos, t_last, origin);
}

}  // namespace spreadlab::record
