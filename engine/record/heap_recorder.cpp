#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "engine/record/bytes.h"
#include "engine/record/recorders.h"

namespace spreadlab::record {

namespace {
// bin width over D: the fast tier's heap is ~5 D high, and its slope must span 3 bins or more
constexpr double kBinOverD = 0.5;
}  // namespace

void HeapRecorder::sample(const Model& m, const State& s, const scene::CaseParams& c) {
  const double D = c.D, w = kBinOverD * D, xf = s.blade.x_front;
  double top[kBins];
  std::fill(top, top + kBins, -1.0);  // -1: empty bin
  for (size_t k = 0; k < s.n_clumps(); ++k) {
    const double l = s.pos[k].x - xf;
    if (l < 0 || s.pos[k].z < 0) continue;
    const int b = static_cast<int>(l / w);
    if (b >= kBins) continue;
    top[b] = std::max(top[b], s.pos[k].z + 0.5 * m.types[static_cast<size_t>(s.clump_type[k])].d_v);
  }
  int crest = 0;
  for (int b = 1; b < kBins && top[b] >= 0; ++b)
    if (top[b] > top[crest]) crest = b;
  int toe = crest;
  while (toe + 1 < kBins && top[toe + 1] >= 0) ++toe;
  const double H = std::max(top[crest], 0.0);
  // least squares h = a + slope l over the bins between 20 % and 80 % of the crest height
  double n = 0, sl = 0, sh = 0, sll = 0, slh = 0;
  for (int b = crest + 1; b <= toe; ++b) {
    if (top[b] < 0.2 * H || top[b] > 0.8 * H) continue;
    const double l = (b + 0.5) * w;
    n += 1;
    sl += l;
    sh += top[b];
    sll += l * l;
    slh += l * top[b];
  }
  double angle = std::numeric_limits<double>::quiet_NaN();
  const double den = n * sll - sl * sl;
  if (n >= kMinBins && den > 0) angle = std::atan(-(n * slh - sl * sh) / den) * 180 / std::numbers::pi;
  t.push_back(s.time);
  angle_deg.push_back(angle);
  crest_over_D.push_back(H / D);
  toe_over_D.push_back(top[crest] >= 0 ? (toe + 1) * kBinOverD : 0.0);
  bins.push_back(n);
}

std::string HeapRecorder::csv() const {
  std::string o = "t,angle_deg,crest_over_D,toe_over_D,bins\n";
  char buf[128];
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(angle_deg[i])) continue;  // no slope to fit (fewer than 3 bins): left out
    std::snprintf(buf, sizeof buf, "%.10g,%.6g,%.6g,%.1f,%.0f\n", t[i], angle_deg[i], crest_over_D[i], toe_over_D[i], bins[i]);
    o += buf;
  }
  return o;
}

void HeapRecorder::save(std::string& out) const {
  for (const auto* v : {&t, &angle_deg, &crest_over_D, &toe_over_D, &bins}) put_vector(out, *v);
}
void HeapRecorder::load(const std::string& in, size_t& pos, const std::string& origin) {
  for (auto* v : {&t, &angle_deg, &crest_over_D, &toe_over_D, &bins}) get_vector(in, pos, *v, origin);
}

}  // namespace spreadlab::record
