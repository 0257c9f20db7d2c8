#include "render/engine_view/snapshot_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace spreadlab::render {
namespace {

double wrap(double y, double W) { return W > 0 ? y - W * std::floor(y / W) : y; }

Vec3f clump_centre(const record::Snapshot::Clump& c, double W) {
  return {float(c.pos[0]), float(wrap(c.pos[1], W)), float(c.pos[2])};
}

}  // namespace

std::vector<uint8_t> gap_region_clumps(const record::Snapshot& s, double reach_over_D) {
  std::vector<uint8_t> f(s.clumps.size(), 0);
  const double r = reach_over_D * s.D;
  const double x_lo = s.blade_x_front - s.blade_thickness - r, x_hi = s.blade_x_front + r;
  const double z_hi = s.blade_z_edge + r;
  for (size_t c = 0; c < s.clumps.size(); ++c) {
    const double* p = s.clumps[c].pos;
    f[c] = p[0] >= x_lo && p[0] <= x_hi && p[2] <= z_hi ? 1 : 0;
  }
  return f;
}

std::vector<std::string> overlay_lines(const record::Snapshot& s, const ViewOptions& opt) {
  std::vector<std::string> out;
  char buf[160];
  const double t0 = s.t0 > 0 ? s.t0 : 1.0;
  const double D = s.D > 0 ? s.D : 1.0;
  std::snprintf(buf, sizeof buf, "t = %.4f ms   t/t0 = %.2f", s.time * 1e3, s.time / t0);
  out.emplace_back(buf);
  std::snprintf(buf, sizeof buf, "gap = %.2f D   speed = %.3g m/s", s.blade_z_edge / D, s.blade_speed);
  out.emplace_back(buf);
  if (opt.jam_active) {
    std::snprintf(buf, sizeof buf, "JAM   dt/t0 = %.2f", opt.jam_duration_s / t0);
    out.emplace_back(buf);
  }
  for (const auto& l : opt.extra_overlay) out.push_back(l);
  return out;
}

SceneView scene_view_from_snapshot(const record::Snapshot& s, const ViewOptions& opt) {
  SceneView v;
  const double W = s.width;
  const double D = s.D > 0 ? s.D : 1e-4;
  const double U = std::abs(s.U) > 0 ? std::abs(s.U) : 1.0;
  v.colour_mode = opt.colour;

  // Per-clump values.
  std::vector<uint8_t> jam_flags;
  if (opt.colour == ColourMode::InJam) {
    if (opt.clump_in_jam.size() == s.clumps.size()) jam_flags = opt.clump_in_jam;
    else if (opt.jam_active) jam_flags = gap_region_clumps(s);
    else jam_flags.assign(s.clumps.size(), 0);
  }
  int max_class = 0;
  std::vector<float> value(s.clumps.size(), 0.f);
  for (size_t c = 0; c < s.clumps.size(); ++c) {
    const auto& k = s.clumps[c];
    max_class = std::max(max_class, int(k.size_class));
    switch (opt.colour) {
      case ColourMode::SizeClass: value[c] = float(k.size_class); break;
      case ColourMode::Speed:
        value[c] = float(std::sqrt(k.vel[0] * k.vel[0] + k.vel[1] * k.vel[1] + k.vel[2] * k.vel[2]));
        break;
      case ColourMode::UxOverU: value[c] = float(k.vel[0] / U); break;
      case ColourMode::ClumpId: value[c] = float(c); break;
      case ColourMode::InJam: value[c] = jam_flags[c] ? 1.f : 0.f; break;
    }
  }
  switch (opt.colour) {
    case ColourMode::SizeClass:
      v.value_min = 0.f;
      v.value_max = float(std::max(max_class, 1));
      {
        static const char* names[] = {"15-25 um", "25-35 um", "35-45 um", "45-55 um", "fines"};
        for (int i = 0; i <= max_class; ++i) v.class_labels.emplace_back(i < 5 ? names[i] : "class " + std::to_string(i));
      }
      v.legend_title = "size class";
      break;
    case ColourMode::Speed:
      v.value_min = 0.f;
      v.value_max = float(opt.speed_max_over_U * U);
      v.legend_title = "speed (m/s)";
      break;
    case ColourMode::UxOverU:
      v.value_min = -opt.ux_range;
      v.value_max = opt.ux_range;
      v.legend_title = "u_x / U";
      break;
    case ColourMode::ClumpId:
      v.value_min = 0.f;
      v.value_max = float(std::max<size_t>(s.clumps.size(), 1));
      v.legend_title = "clump id";
      break;
    case ColourMode::InJam:
      v.value_min = 0.f;
      v.value_max = 1.f;
      v.legend_title = "in a jam";
      break;
  }

  v.spheres.resize(s.spheres.size());
  for (size_t i = 0; i < s.spheres.size(); ++i) {
    const auto& sp = s.spheres[i];
    const uint32_t c = sp.clump;
    v.spheres[i] = {{sp.pos[0], sp.pos[1], sp.pos[2]}, sp.radius, c < value.size() ? value[c] : 0.f, c};
  }

  // Force chains: clump pairs with their summed normal force.
  if (opt.chains && !s.contacts.empty()) {
    std::vector<std::pair<uint64_t, float>> pairs;
    pairs.reserve(s.contacts.size());
    for (const auto& ct : s.contacts) {
      if (ct.a >= s.spheres.size() || ct.b >= s.spheres.size()) continue;
      uint32_t a = s.spheres[ct.a].clump, b = s.spheres[ct.b].clump;
      if (a == b || a >= s.clumps.size() || b >= s.clumps.size()) continue;
      if (a > b) std::swap(a, b);
      pairs.emplace_back((uint64_t(a) << 32) | b, ct.fn);
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (size_t i = 0; i < pairs.size();) {
      const uint64_t key = pairs[i].first;
      double f = 0;
      for (; i < pairs.size() && pairs[i].first == key; ++i) f += pairs[i].second;
      if (f < opt.chain_min_force) continue;
      const Vec3f a = clump_centre(s.clumps[key >> 32], W), b = clump_centre(s.clumps[key & 0xffffffffu], W);
      if (W > 0 && std::abs(double(b[1]) - double(a[1])) > 0.5 * W) continue;  // crosses the y boundary
      v.chains.push_back({a, b, float(f)});
    }
  }

  // Blade, domain, base.
  const float zb = float(s.blade_z_edge);
  const float z_top = float(std::max(s.gap, s.blade_z_edge) + s.blade_height);
  v.boxes.push_back({{float(s.blade_x_front - s.blade_thickness), 0.f, zb},
                     {float(s.blade_x_front), float(W), zb + float(s.blade_height)}, kBladeColour, false});
  const float cd = float(s.cylinder_d > 0 ? s.cylinder_d : D);
  v.domain_lo = {0.f, 0.f, -cd};
  v.domain_hi = {float(s.length), float(W), z_top};
  v.boxes.push_back({v.domain_lo, v.domain_hi, kDomainColour, true});
  const int count = s.cylinder_d > 0 ? int(std::floor(s.length / s.cylinder_d)) : 0;
  if (count > 0)
    v.bases.push_back({0.5f * cd, 0.5f * cd + float(count - 1) * cd, cd, 0.5f * cd, -0.5f * cd, 0.f, float(W),
                       kBaseColour});
  v.blade_front_x = float(s.blade_x_front);
  v.blade_edge_z = zb;
  v.jam_marker = opt.jam_active;
  if (opt.overlay) v.overlay = overlay_lines(s, opt);
  return v;
}

SceneView scene_view_from_session(const record::SpreadingSession& session, const ViewOptions& opt) {
  return scene_view_from_snapshot(session.snapshot(), opt);
}

}  // namespace spreadlab::render
