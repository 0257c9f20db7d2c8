#include "render/engine_view/patch_images.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/analysis/layer_csv.h"
#include "engine/analysis/patch_map.h"
#include "engine/analysis/run_analysis.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"
#include "render/engine_view/snapshot_view.h"
#include "render/image_io.h"

namespace spreadlab::render {
namespace {

void tint_rect(std::vector<uint8_t>& img, int w, int h, const Camera& cam, float x0, float x1, float y0, float y1,
               float z, float alpha) {
  float px[4], py[4];
  const Vec3f corners[4] = {{x0, y0, z}, {x1, y0, z}, {x0, y1, z}, {x1, y1, z}};
  for (int k = 0; k < 4; ++k)
    if (!cam.project(corners[k], w, h, px[k], py[k])) return;
  const int ix0 = std::max(0, int(std::floor(*std::min_element(px, px + 4))));
  const int ix1 = std::min(w - 1, int(std::ceil(*std::max_element(px, px + 4))) - 1);
  const int iy0 = std::max(0, int(std::floor(*std::min_element(py, py + 4))));
  const int iy1 = std::min(h - 1, int(std::ceil(*std::max_element(py, py + 4))) - 1);
  for (int y = iy0; y <= iy1; ++y)
    for (int x = ix0; x <= ix1; ++x) {
      uint8_t* p = &img[(size_t(y) * size_t(w) + size_t(x)) * 4];
      const bool edge = x == ix0 || x == ix1 || y == iy0 || y == iy1;
      const float a = edge ? 0.9f : alpha;
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::lround((1 - a) * p[c] + a * kEmptyBinTint[c]));
    }
}

}  // namespace

void tint_empty_bins(std::vector<uint8_t>& rgba, int width, int height, const Camera& cam,
                     const analysis::PatchResult& r, double W, float z, float alpha) {
  const double D = r.params.D;
  const double dx = r.params.dx_over_D * D, dy = r.params.dy_over_D * D;
  for (int k = 0; k < r.nx; ++k)
    for (int j = 0; j < r.ny; ++j) {
      if (!r.is_empty(k, j)) continue;
      const float x0 = float(r.bin_x_start_over_D(k) * D), x1 = float(x0 + dx);
      const double y0 = r.bin_y_start_over_D(j) * D, y1 = y0 + dy;
      if (W > 0 && y1 > W) {
        tint_rect(rgba, width, height, cam, x0, x1, float(y0), float(W), z, alpha);
        tint_rect(rgba, width, height, cam, x0, x1, 0.f, float(y1 - W), z, alpha);
      } else {
        tint_rect(rgba, width, height, cam, x0, x1, float(y0), float(y1), z, alpha);
      }
    }
}

PatchImages write_patch_images(const std::string& run_dir, const std::string& out_dir, HeadlessRenderer& renderer,
                               const record::Snapshot& last, const RenderOptions& ropt) {
  namespace fs = std::filesystem;
  const fs::path rd(run_dir);
  if (!fs::exists(rd / "layer.csv") || !fs::exists(rd / "summary.json"))
    throw InputError(run_dir + ": patch maps need layer.csv and summary.json (a finished run)");
  std::ifstream in(rd / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const std::exception& e) {
    throw InputError((rd / "summary.json").string() + ": " + e.what());
  }
  const analysis::RunInfo info = analysis::parse_run_info(j, (rd / "summary.json").string());
  const analysis::Layer layer = analysis::read_layer_csv((rd / "layer.csv").string());
  analysis::PatchParams p;
  p.D = info.D;
  p.gap_over_D = info.gap_over_D;
  p.width_over_D = info.width_over_D;
  p.critical_gap_over_D = info.critical_gap_over_D;
  p.spread_speed = info.speed;
  if (info.has_window) {
    p.x_from_over_D = info.x_from_over_D;
    p.x_to_over_D = info.x_to_over_D;
    if (info.t_end > info.t_start) p.spread_time_s = info.t_end - info.t_start;
  }
  PatchImages out;
  out.result = analysis::analyse_patches(layer, p);
  fs::create_directories(out_dir);
  out.map = (fs::path(out_dir) / "patch_map.png").string();
  write_file_atomic(out.map, analysis::patch_map_png(layer, out.result));

  // The top view of the last state, bins tinted at the layer's top (the gap height).
  ViewOptions vo;
  vo.chains = false;
  vo.extra_overlay.push_back("empty bins (Eq. 5) in red");
  SceneView v = scene_view_from_snapshot(last, vo);
  v.boxes.erase(v.boxes.begin());  // no blade: it would hide the layer end from above
  const Camera cam = camera_preset(CameraPreset::Top, v, renderer.aspect());
  RenderOptions ro = ropt;
  ro.show_chains = false;
  renderer.draw(v, cam, ro);
  std::vector<uint8_t> rgba;
  renderer.read_rgba(rgba);
  tint_empty_bins(rgba, renderer.width(), renderer.height(), cam, out.result, last.width, float(info.gap_over_D * info.D));
  out.overlay = (fs::path(out_dir) / "patch_overlay.png").string();
  write_png(out.overlay, renderer.width(), renderer.height(), rgba.data());
  return out;
}

}  // namespace spreadlab::render
