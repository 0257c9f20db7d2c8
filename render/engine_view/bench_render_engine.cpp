// bench_render_engine [--spheres N] [--frames F] [--width W --height H] [--chains 0|1]
// The whole headless path per frame: Snapshot -> SceneView -> draw -> read back (GL order, as
// for the movie pipe), on a synthetic snapshot (synthetic_snapshot.h). Prints ms per stage.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "render/engine_view/snapshot_view.h"
#include "render/engine_view/synthetic_snapshot.h"
#include "render/gl_context.h"
#include "render/headless.h"

using namespace spreadlab::render;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int spheres = 50000, frames = 20, width = 1280, height = 720, chains = 1;
  std::string camera = "side";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--spheres") spheres = std::atoi(argv[i + 1]);
    else if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--width") width = std::atoi(argv[i + 1]);
    else if (a == "--height") height = std::atoi(argv[i + 1]);
    else if (a == "--chains") chains = std::atoi(argv[i + 1]);
    else if (a == "--camera") camera = argv[i + 1];
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  keep_freed_memory_for_software_gl();
  const spreadlab::record::Snapshot snap = make_synthetic_snapshot(spheres);
  HeadlessRenderer r(width, height);
  ViewOptions vo;
  vo.chains = chains != 0;
  RenderOptions ro;
  ro.show_chains = vo.chains;
  const CameraPreset preset = camera_preset_from_name(camera);
  std::vector<uint8_t> px;
  double t_view = 0, t_draw = 0, t_read = 0;
  size_t nchains = 0;
  std::vector<double> totals;
  for (int f = -2; f < frames; ++f) {  // two warm-up frames
    const auto a = Clock::now();
    const SceneView v = scene_view_from_snapshot(snap, vo);
    const auto b = Clock::now();
    r.draw(v, camera_preset(preset, v, r.aspect()), ro);
    r.finish();
    const auto c = Clock::now();
    r.read_rgba_gl(px);
    const auto d = Clock::now();
    nchains = v.chains.size();
    if (f < 0) continue;
    t_view += std::chrono::duration<double, std::milli>(b - a).count();
    t_draw += std::chrono::duration<double, std::milli>(c - b).count();
    t_read += std::chrono::duration<double, std::milli>(d - c).count();
    totals.push_back(std::chrono::duration<double, std::milli>(d - a).count());
  }
  std::sort(totals.begin(), totals.end());
  const double n = frames > 0 ? frames : 1;
  std::printf("%s | %dx%d | %zu spheres, %zu clumps, %zu contacts -> %zu chains | camera %s\n",
              r.context().gl_renderer().c_str(), width, height, snap.spheres.size(), snap.clumps.size(),
              snap.contacts.size(), nchains, camera.c_str());
  std::printf("ms per frame: view %.1f  draw %.1f  readback %.1f  total %.1f (mean of %d)  median %.1f  best %.1f\n",
              t_view / n, t_draw / n, t_read / n, (t_view + t_draw + t_read) / n, frames,
              totals.empty() ? 0.0 : totals[totals.size() / 2], totals.empty() ? 0.0 : totals.front());
  return 0;
}
