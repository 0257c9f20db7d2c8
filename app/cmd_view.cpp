// spreadlab view [SCENE.toml | RUNDIR] [--set KEY=VALUE]... : the interactive window.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "engine/util/errors.h"

#ifdef SPREADLAB_HAVE_VIEW
#include <filesystem>

#include "app/ui_app.h"
#include "engine/scene/scene.h"
#endif

namespace spreadlab::app {
namespace {

// CPU seconds of the whole process (window, llvmpipe and engine threads): a frame cost that,
// unlike the wall time, does not depend much on what else the machine runs.
[[maybe_unused]] double process_cpu_s() {  // unused when the renderer is not built
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct ViewArgs {
  std::string source;
  std::vector<std::string> sets;
  int threads = 1;
  int engine_nice = 0;
  int width = 1280, height = 720;
  int steps_per_frame = 20;
  bool paused = false, free_run = false, light = false;
  std::string camera = "gap";
  long long frames = 0;
  std::string screenshot;
  std::string render_scale = "auto";
  double orbit_deg = 0;
  double target_fps = 24;  // above the 20 fps to keep: the auto scale hovers around its target
};

void add_view(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view", "the interactive window (GLFW + Dear ImGui): the live engine or a replayed run directory");
  cmd->add_option("source", a->source,
                  "scene file (.toml, simulated live) or run directory (its snapshots replayed); "
                  "default assets/scenes/demo.toml, else ci.toml");
  cmd->add_option("--set", a->sets, "override a scene key, KEY=VALUE (repeatable), e.g. blade.gap_over_D=2.0");
  cmd->add_option("--threads", a->threads, "engine OpenMP threads (default 1: the software renderer uses the others)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--engine-nice", a->engine_nice,
                  "niceness of the engine thread over the window's (0..19; higher: the window draws first)")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  cmd->add_option("--width", a->width, "window width")->check(CLI::Range(64, 16384));
  cmd->add_option("--height", a->height, "window height")->check(CLI::Range(64, 16384));
  cmd->add_option("--steps-per-frame", a->steps_per_frame, "engine steps per drawn frame")->check(CLI::Range(1, 1000000));
  cmd->add_flag("--fast", a->free_run, "step the engine as fast as it goes instead of steps per frame");
  cmd->add_flag("--paused", a->paused, "start with the engine paused");
  cmd->add_flag("--light", a->light, "light background (projectors)");
  cmd->add_option("--camera", a->camera, "initial camera: gap, side, top, follow, oblique");
  cmd->add_option("--frames", a->frames, "close after N frames and print the mean frame time (benchmarks)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--orbit", a->orbit_deg,
                  "with --frames: turn the camera by this many degrees a frame (a user dragging; a paused, "
                  "untouched window redraws only the UI)");
  cmd->add_option("--screenshot", a->screenshot, "with --frames: write the last frame to this PNG (full resolution)");
  cmd->add_option("--render-scale", a->render_scale,
                  "3-D scene resolution as a fraction of the window: auto (toward --target-fps) or 0.25..1 "
                  "(1: full resolution); the panels stay sharp")
      ->capture_default_str();
  cmd->add_option("--target-fps", a->target_fps, "frame rate the auto render scale aims at")
      ->check(CLI::Range(1.0, 240.0))
      ->capture_default_str();
  cmd->callback([a]() {
#ifndef SPREADLAB_HAVE_VIEW
    (void)a;
    throw std::runtime_error("spreadlab was built without the window (needs libglfw3-dev and libimgui-dev)");
#else
    ViewAppOptions o;
    const std::string src = a->source.empty() ? default_scene_path() : a->source;
    if (!std::filesystem::is_directory(src)) {
      scene::Scene sc = scene::Scene::load(src);  // InputError: exit 2
      for (const auto& s : a->sets) sc.set(s);
      o.scene = sc;
    } else {
      if (!a->sets.empty()) throw InputError("--set applies to a scene, not to a replayed run directory");
      o.source = src;
    }
    o.width = a->width;
    o.height = a->height;
    o.light_background = a->light;
    o.engine.threads = a->threads;
    o.engine.nice = a->engine_nice;
    o.engine.start_running = !a->paused;
    o.engine.steps_per_frame = a->steps_per_frame;
    o.engine.free_run = a->free_run;
    try {
      o.render_scale = render::parse_render_scale(a->render_scale);
    } catch (const std::exception& e) {
      throw InputError(std::string("--render-scale: ") + e.what());
    }
    o.target_fps = a->target_fps;
    try {
      o.camera = render::camera_preset_from_name(a->camera);
    } catch (const std::exception& e) {
      throw InputError(std::string("--camera: ") + e.what());
    }
    ViewApp app(o);
    if (a->frames <= 0) {
      app.run();
      return;
    }
    // benchmark: wait for the engine, then time N frames with it running
    const auto t_wait = std::chrono::steady_clock::now();
    while (!app.replaying() && !app.engine_ready() && app.frame()) {
      if (std::chrono::steady_clock::now() - t_wait > std::chrono::minutes(30)) break;
    }
    const int64_t step0 = app.engine_frame() ? app.engine_frame()->step : 0;
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = process_cpu_s();
    long long n = 0;
    double scale_sum = 0;
    for (; n < a->frames; ++n) {
      if (a->orbit_deg != 0) app.camera().orbit(static_cast<float>(a->orbit_deg * 3.14159265358979 / 180.0), 0.f);
      if (!app.frame()) break;
      scale_sum += app.render_scale();
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = process_cpu_s() - cpu0;
    const auto f = app.engine_frame();
    const int64_t steps = f ? f->step - step0 : 0;
    std::printf("view: %lld frames at %dx%d in %.2f s: %.1f ms/frame (%.1f fps); %zu spheres drawn; engine %lld steps "
                "(%.0f steps/s)\n",
                n, app.width(), app.height(), wall, n > 0 ? 1e3 * wall / n : 0.0, wall > 0 ? n / wall : 0.0,
                app.last_view().spheres.size(), static_cast<long long>(steps), wall > 0 ? steps / wall : 0.0);
    std::printf("view: render scale %s: mean %.2f, last %.2f (%d changes); process CPU %.1f ms/frame (%.2f cores)\n",
                app.render_scale_auto() ? "auto" : "fixed", n > 0 ? scale_sum / n : 0.0, app.render_scale(),
                app.render_scale_controller().changes(), n > 0 ? 1e3 * cpu / n : 0.0, wall > 0 ? cpu / wall : 0.0);
    if (!a->screenshot.empty() && !app.screenshot(a->screenshot)) throw std::runtime_error(app.last_error());
#endif
  });
}

const CommandRegistrar reg("view", &add_view);

}  // namespace
}  // namespace spreadlab::app
