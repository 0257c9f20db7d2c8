#include "engine/analysis/patch_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include <stb/stb_easy_font.h>

namespace spreadlab::analysis {
namespace {

struct Canvas {
  Image img;
  Canvas(int w, int h) {
    img.width = w;
    img.height = h;
    img.channels = 3;
    img.pixels.assign(static_cast<size_t>(w) * h * 3, 255);
  }
  void set(int x, int y, const unsigned char c[3], double alpha = 1.0) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    unsigned char* p = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 3];
    for (int i = 0; i < 3; ++i) p[i] = static_cast<unsigned char>(std::lround(p[i] * (1 - alpha) + c[i] * alpha));
  }
  void rect(double x0, double y0, double x1, double y1, const unsigned char c[3], double alpha = 1.0) {
    for (int y = static_cast<int>(std::floor(y0)); y < static_cast<int>(std::ceil(y1)); ++y)
      for (int x = static_cast<int>(std::floor(x0)); x < static_cast<int>(std::ceil(x1)); ++x) set(x, y, c, alpha);
  }
  // Text with stb_easy_font (glyphs about 7 px high at scale 1).
  void text(double x, double y, const std::string& s, int scale, const unsigned char c[3]) {
    static char buf[99999];
    std::string t = s;
    unsigned char col[4] = {c[0], c[1], c[2], 255};
    const int quads = stb_easy_font_print(0, 0, t.data(), col, buf, sizeof buf);
    for (int q = 0; q < quads; ++q) {
      const float* v = reinterpret_cast<const float*>(buf + q * 64);
      // vertices are 16 bytes: x, y, z, rgba; quad corners 0 and 2 are opposite
      const float* v2 = reinterpret_cast<const float*>(buf + q * 64 + 32);
      rect(x + v[0] * scale, y + v[1] * scale, x + v2[0] * scale, y + v2[1] * scale, c);
    }
  }
  static int text_width(const std::string& s, int scale) {
    std::string t = s;
    return stb_easy_font_width(t.data()) * scale;
  }
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

Image draw_patch_map(const Layer& layer, const PatchResult& r) {
  const double D = r.params.D, W = r.params.width_over_D;
  const double Lx = r.x_to_over_D - r.x_from_over_D;
  const double ppd = std::clamp(1800.0 / Lx, 3.0, 40.0);
  const double ppd_y = std::max(ppd, 160.0 / W);
  const int ml = 70, mr = 30, mt = 44, legend_h = 12, mb = 64;
  const int sw = static_cast<int>(std::ceil(Lx * ppd)), sh = static_cast<int>(std::ceil(W * ppd_y));
  Canvas cv(ml + sw + mr, mt + sh + 6 + legend_h + mb);
  const unsigned char base[3] = {236, 226, 204}, black[3] = {0, 0, 0}, red[3] = {220, 20, 30},
                      grey[3] = {90, 90, 90};
  auto px = [&](double x_over_D) { return ml + (x_over_D - r.x_from_over_D) * ppd; };
  auto py = [&](double y_over_D) { return mt + sh - y_over_D * ppd_y; };  // y up
  cv.rect(ml, mt, ml + sw, mt + sh, base);

  // Clumps, lowest first so the top of the layer shows.
  std::vector<size_t> idx;
  for (size_t i = 0; i < layer.size(); ++i) {
    const double u = layer.x[i] / D;
    if (u >= r.x_from_over_D && u <= r.x_to_over_D) idx.push_back(i);
  }
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return layer.z[a] < layer.z[b]; });
  const double v_ref = std::numbers::pi / 6.0 * D * D * D;
  for (size_t i : idx) {
    const double dv = layer.has_d_v() ? layer.d_v[i] : std::cbrt(6.0 * layer.volume[i] / std::numbers::pi);
    const double s = std::clamp(layer.volume[i] / v_ref, 0.0, 1.5) / 1.5;  // 0 small .. 1 large
    const unsigned char c[3] = {static_cast<unsigned char>(150 - 120 * s), static_cast<unsigned char>(180 - 120 * s),
                                static_cast<unsigned char>(235 - 90 * s)};
    double yw = std::fmod(layer.y[i] / D, W);
    if (yw < 0) yw += W;
    const double rx = std::max(0.8, 0.5 * dv / D * ppd), ry = std::max(0.8, 0.5 * dv / D * ppd_y);
    const double cx = px(layer.x[i] / D);
    for (double shift : {-W, 0.0, W}) {
      const double cy = py(yw + shift);
      for (int y = static_cast<int>(std::floor(cy - ry)); y <= static_cast<int>(std::ceil(cy + ry)); ++y) {
        if (y < mt || y >= mt + sh) continue;
        for (int x = static_cast<int>(std::floor(cx - rx)); x <= static_cast<int>(std::ceil(cx + rx)); ++x) {
          if (x < ml || x >= ml + sw) continue;
          const double ex = (x + 0.5 - cx) / rx, ey = (y + 0.5 - cy) / ry;
          if (ex * ex + ey * ey <= 1.0) cv.set(x, y, c);
        }
      }
    }
  }

  // Empty bins: one red tint over their union (periodic in y).
  std::vector<char> mask(static_cast<size_t>(sw) * sh, 0);
  for (int k = 0; k < r.nx; ++k)
    for (int j = 0; j < r.ny; ++j) {
      if (!r.is_empty(k, j)) continue;
      const double x0 = px(r.bin_x_start_over_D(k)) - ml, x1 = x0 + r.params.dx_over_D * ppd;
      const double y0 = r.bin_y_start_over_D(j), y1 = y0 + r.params.dy_over_D;
      for (double shift : {0.0, -W}) {
        const double ya = y0 + shift, yb = y1 + shift;  // in y/D
        const int ra = static_cast<int>(std::floor(sh - yb * ppd_y)), rb = static_cast<int>(std::ceil(sh - ya * ppd_y));
        for (int y = std::max(0, ra); y < std::min(sh, rb); ++y)
          for (int x = std::max(0, static_cast<int>(std::floor(x0))); x < std::min(sw, static_cast<int>(std::ceil(x1))); ++x)
            mask[static_cast<size_t>(y) * sw + x] = 1;
      }
    }
  for (int y = 0; y < sh; ++y)
    for (int x = 0; x < sw; ++x)
      if (mask[static_cast<size_t>(y) * sw + x]) cv.set(ml + x, mt + y, red, 0.55);

  // Frame, legend row, axes.
  cv.rect(ml - 1, mt - 1, ml + sw + 1, mt, black);
  cv.rect(ml - 1, mt + sh, ml + sw + 1, mt + sh + 1, black);
  cv.rect(ml - 1, mt - 1, ml, mt + sh + 1, black);
  cv.rect(ml + sw, mt - 1, ml + sw + 1, mt + sh + 1, black);
  const int ly = mt + sh + 6;
  for (int k : r.legend_bins) {
    const double x0 = px(r.bin_x_start_over_D(k));
    cv.rect(x0, ly, x0 + std::max(1.0, r.params.stride_x_over_D * ppd - 1.0), ly + legend_h, red);
  }
  const int ay = ly + legend_h + 4;
  cv.rect(ml, ay, ml + sw, ay + 1, black);
  double step = 1;
  for (double s : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0}) {
    step = s;
    if (Lx / s <= 20) break;
  }
  for (double t = std::ceil(r.x_from_over_D / step) * step; t <= r.x_to_over_D + 1e-9; t += step) {
    const double x = px(t);
    cv.rect(x, ay, x + 1, ay + 6, black);
    const std::string lab = fmt("%g", t);
    cv.text(x - Canvas::text_width(lab, 2) / 2.0, ay + 9, lab, 2, black);
  }
  const std::string xl = "x / D";
  cv.text(ml + sw / 2.0 - Canvas::text_width(xl, 2) / 2.0, ay + 32, xl, 2, black);
  cv.text(8, py(W) - 2, fmt("%g", W), 2, black);
  cv.text(8, py(0) - 12, "0", 2, black);
  cv.text(8, py(W / 2) - 7, "y/D", 2, black);
  cv.text(8, ly - 1, "legend", 1, red);
  char title[256];
  std::snprintf(title, sizeof title,
                "patch map: gap/D = %g, red = empty bins (Eq. 5), %zu patches, longest %g D, coverage %.3f",
                r.params.gap_over_D, r.patches.size(), r.longest_over_D, r.coverage);
  cv.text(ml, 10, title, 2, grey);
  return cv.img;
}

std::string patch_map_png(const Layer& layer, const PatchResult& r) { return encode_png(draw_patch_map(layer, r)); }

}  // namespace spreadlab::analysis
