// bench_render: headless frame time of the shared renderer on synthetic scenes (not a test).
//   bench_render [--sizes 10000,50000,100000] [--width 1280] [--height 720] [--frames 10]
//                [--camera side,oblique,gap] [--backend egl] [--sort] [--quads] [--chains] [--readback]
//                [--radius-scale S] [--png DIR]
// Prints ms/frame (median, best and mean over --frames frames after one warm-up frame, each
// glFinish'd) and the process CPU time per frame (llvmpipe threads included: on a busy shared
// machine, wall times swing; CPU time / cores is the steadier figure).
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "render/headless.h"
#include "render/synthetic_scene.h"

using namespace spreadlab::render;

// Process CPU time (all threads, llvmpipe's included), ms.
static double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

static std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) out.push_back(t);
  return out;
}

int main(int argc, char** argv) {
  std::string sizes = "10000,50000,100000", cameras = "side,oblique,gap", backend = "egl", png_dir;
  int width = 1280, height = 720, frames = 10;
  bool sort = false, chains = false, readback = false;
  float radius_scale = 1.f;
  bool quads = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench_render: %s needs a value\n", a.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (a == "--sizes") sizes = next();
    else if (a == "--width") width = std::atoi(next().c_str());
    else if (a == "--height") height = std::atoi(next().c_str());
    else if (a == "--frames") frames = std::atoi(next().c_str());
    else if (a == "--camera") cameras = next();
    else if (a == "--backend") backend = next();
    else if (a == "--sort") sort = true;
    else if (a == "--quads") quads = true;
    else if (a == "--radius-scale") radius_scale = float(std::atof(next().c_str()));
    else if (a == "--chains") chains = true;
    else if (a == "--readback") readback = true;
    else if (a == "--png") png_dir = next();
    else { std::fprintf(stderr, "bench_render: unknown option %s\n", a.c_str()); return 2; }
  }
  try {
    HeadlessRenderer r(width, height, backend);
    std::printf("renderer: %s (%s), backend %s, %dx%d, %d frames, sort %s, chains %s, readback %s\n",
                r.context().gl_renderer().c_str(), r.context().gl_version().c_str(), r.context().backend().c_str(),
                width, height, frames, sort ? "on" : "off", chains ? "on" : "off", readback ? "on" : "off");
    std::vector<uint8_t> pixels;
    for (const std::string& n : split(sizes)) {
      SyntheticSceneOptions so;
      so.spheres = std::atoi(n.c_str());
      so.chain_fraction = chains ? 0.3f : 0.f;
      const SceneView view = make_synthetic_scene(so);
      for (const std::string& cname : split(cameras)) {
        const Camera cam = camera_preset(camera_preset_from_name(cname), view, r.aspect());
        RenderOptions opt;
        opt.sort_front_to_back = sort;
        opt.radius_scale = radius_scale;
        opt.force_quads = quads;
        opt.show_chains = chains;
        r.draw(view, cam, opt);  // warm-up: buffer growth, shader JIT
        r.finish();
        double sum = 0, best = 1e30, submit = 0, cpu = 0;
        std::vector<double> all;
        rusage ru0{}, ru1{};
        getrusage(RUSAGE_SELF, &ru0);
        for (int f = 0; f < frames; ++f) {
          const double c0 = cpu_ms();
          const auto t0 = std::chrono::steady_clock::now();
          r.draw(view, cam, opt);
          submit += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          if (readback) r.read_rgba_gl(pixels);
          r.finish();
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          cpu += cpu_ms() - c0;
          all.push_back(ms);
          sum += ms;
          best = std::min(best, ms);
        }
        getrusage(RUSAGE_SELF, &ru1);
        const long faults = (ru1.ru_minflt - ru0.ru_minflt) / std::max(frames, 1);
        std::sort(all.begin(), all.end());
        std::printf("%7zu spheres  camera %-8s  median %6.1f ms/frame  best %6.1f  mean %6.1f  (cpu %.1f ms, submit %.1f; %zu as quads; %ld page faults)\n",
                    view.spheres.size(), cname.c_str(), all[all.size() / 2], best, sum / frames, cpu / frames,
                    submit / frames, r.renderer().last_stats().quad_spheres, faults);
        std::fflush(stdout);
        if (!png_dir.empty()) r.save_png(png_dir + "/bench_" + n + "_" + cname + ".png");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
