// spreadlab render SCENE.toml | RUNDIR --out DIR [--movie] [--frames] [--jams] [--width W --height H]
//     [--fps F] [--frame-interval-over-t0 X] [--camera gap|side|top|follow|oblique]
//     [--colour class|speed|ux|id|jam] [--chains] [--light] [--set KEY=VALUE]... [--write-run]
// Headless (EGL, no display): from a scene, simulate and render while it runs; from a run
// directory, replay its snapshots. render/engine_view/render_driver.h does the work.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "engine/scene/scene.h"
#include "engine/util/errors.h"
#include "render/colour_map.h"
#include "render/engine_view/render_driver.h"

namespace spreadlab::app {
namespace {

struct RenderArgs {
  std::string input, out, camera = "side", colour = "class";
  std::vector<std::string> sets;
  render::RenderJob job;
  bool frames = false, chains = false, no_patches = false;
  bool quiet = false;
};

void add_render(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand(
      "render", "headless frames, movies, jam clips and patch maps of a scene (simulated) or a run directory (replayed)");
  c->add_option("input", a->input, "scene file (TOML) to simulate, or a run directory to replay")->required();
  c->add_option("--out", a->out, "output folder: frames/, movie.mp4, jams/, patch_map.png")->required();
  c->add_flag("--movie", a->job.movie, "write DIR/movie.mp4 (H.264 through ffmpeg, raw frames piped)");
  c->add_flag("--frames", a->frames, "write PNG frames DIR/frames/frame_NNNNNN.png (default unless --movie or --jams)");
  c->add_flag("--jams", a->job.jams, "one clip DIR/jams/jam_NNN.mp4 per jam (A6) longer than --jam-min-over-t0, + index.json");
  c->add_option("--width", a->job.width, "frame width, px")->capture_default_str();
  c->add_option("--height", a->job.height, "frame height, px")->capture_default_str();
  c->add_option("--fps", a->job.fps, "movie playback frame rate")->capture_default_str();
  c->add_option("--frame-interval-over-t0", a->job.frame_interval_over_t0,
                "simulated time between frames, in t0 = D/U (replay: snapshots at least this far apart; 0 = every snapshot)")
      ->capture_default_str();
  c->add_option("--camera", a->camera, "gap, side, top, follow or oblique")->capture_default_str();
  c->add_option("--colour,--color", a->colour, "class, speed, ux, id or jam")->capture_default_str();
  c->add_flag("--chains", a->chains, "draw the force chains (always on in jam clips)");
  c->add_option("--chain-fraction", a->job.render.chain_fraction, "show only the strongest fraction of chains (0..1]")
      ->capture_default_str();
  c->add_flag("--light", a->job.render.light_background, "light (projector) background");
  c->add_option("--samples", a->job.samples, "MSAA samples (0 = none, 4 on llvmpipe)")->capture_default_str();
  c->add_option("--backend", a->job.backend, "egl, egl-surfaceless or egl-device")->capture_default_str();
  c->add_option("--jam-min-over-t0", a->job.jam.min_over_t0, "clip the jams at least this long, in t0")->capture_default_str();
  c->add_option("--jam-window-over-t0", a->job.jam.window_over_t0, "A6 analysis window, in t0")->capture_default_str();
  c->add_option("--jam-before-over-t0", a->job.jam.before_over_t0, "clip starts this long before the jam, in t0")
      ->capture_default_str();
  c->add_option("--jam-after-over-t0", a->job.jam.after_over_t0, "clip ends this long after the jam, in t0")
      ->capture_default_str();
  c->add_option("--jam-frame-interval-over-t0", a->job.jam.frame_interval_over_t0,
                "simulated time between clip frames, in t0")->capture_default_str();
  c->add_option("--set", a->sets, "scene input: override a scene key, KEY=VALUE (repeatable)");
  c->add_flag("--write-run", a->job.write_run, "scene input: also write the run directory DIR/run (and patch maps)");
  c->add_flag("--no-patches", a->no_patches, "no patch_map.png / patch_overlay.png");
  c->add_option("--threads", a->job.threads, "OpenMP threads for the simulation (default: run.threads)");
  c->add_flag("--quiet", a->quiet, "no progress output");
  c->callback([a]() {
    render::RenderJob job = a->job;
    job.out = a->out;
    try {
      job.camera = render::camera_preset_from_name(a->camera);
      job.view.colour = render::colour_mode_from_name(a->colour == "id" ? "clump" : a->colour);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("render: ") + e.what());
    }
    job.view.chains = a->chains;
    job.render.show_chains = a->chains;
    job.frames = a->frames || (!job.movie && !job.jams);
    job.patches = !a->no_patches;
    job.progress = !a->quiet;
    render::RenderResult r;
    if (std::filesystem::is_directory(a->input)) {
      if (!a->sets.empty()) throw InputError("render: --set applies to a scene file, not a run directory");
      r = render::render_run_dir(a->input, job);
    } else {
      scene::Scene sc = scene::Scene::load(a->input);
      for (const auto& s : a->sets) sc.set(s);
      r = render::render_scene(sc, job);
    }
    std::printf("render: %d frames (%.1f ms a frame to draw, %s) -> %s\n", r.frames, r.draw_ms_mean,
                r.gl_renderer.c_str(), a->out.c_str());
    if (!r.movie.empty()) std::printf("  movie %s\n", r.movie.c_str());
    if (!r.jam_index.empty()) {
      std::printf("  %zu jam clips, index %s\n", r.clips.size(), r.jam_index.c_str());
      for (const auto& c : r.clips)
        std::printf("    %s  t_start %.6g s  %d frames%s\n", c.file.c_str(), c.t_start, c.frames, c.censored ? "  (censored)" : "");
    }
    if (!r.patch_map.empty()) std::printf("  patch map %s, overlay %s\n", r.patch_map.c_str(), r.patch_overlay.c_str());
  });
}

const CommandRegistrar reg("render", &add_render);

}  // namespace
}  // namespace spreadlab::app
