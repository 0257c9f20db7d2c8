// The headless render driver behind `spreadlab render`: frames of a spreading run drawn with
// EGL (no display), from a scene (a SpreadingSession simulated while rendering) or from a run
// directory (its snapshots replayed), as PNG frames (DIR/frames/frame_NNNNNN.png) and/or an
// H.264 movie (DIR/movie.mp4, raw frames piped to ffmpeg), with movies of the jams
// (DIR/jams/jam_NNN.mp4 + index.json, jam_clips.h) and patch maps (patch_images.h).
#pragma once
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "render/camera.h"
#include "render/engine_view/jam_clips.h"
#include "render/engine_view/snapshot_view.h"
#include "render/renderer.h"

namespace spreadlab::render {

struct RenderJob {
  std::string out;                        // output folder (required)
  int width = 1280, height = 720;
  int samples = 0;                        // MSAA
  std::string backend = "egl";
  double fps = 25;                        // movie playback
  double frame_interval_over_t0 = 0.5;    // simulated time between frames (scene); replay: at least this apart
  bool frames = true, movie = false, jams = false;
  bool patches = true;                    // patch map + overlay when the run directory has a layer
  CameraPreset camera = CameraPreset::Side;
  ViewOptions view;                       // colour mode, chains
  RenderOptions render;                   // background etc.
  JamClipOptions jam;                     // thresholds; dir, t0, size and view are filled in
  bool write_run = false;                 // scene: also write the run directory DIR/run
  int threads = 0;                        // OpenMP threads for the simulation (0: run.threads)
  bool progress = true;                   // progress lines on stderr
};

struct RenderResult {
  int frames = 0;                         // main frames drawn
  std::string movie;                      // path, "" if none
  std::vector<ClipInfo> clips;
  std::string jam_index;                  // path of index.json, "" if no --jams
  std::string patch_map, patch_overlay;   // paths, "" if not made
  double draw_ms_mean = 0;                // snapshot -> view -> draw -> read back, per main frame
  std::string gl_renderer;
};

// From a scene: simulates (bed -> lift -> spread) and renders while it runs.
RenderResult render_scene(const scene::Scene& sc, const RenderJob& job);
// From a run directory: replays RUNDIR/snapshots; jams from RUNDIR/flow.csv (A6) with clips of
// the snapshots around them; patch maps from RUNDIR/layer.csv + summary.json.
RenderResult render_run_dir(const std::string& run_dir, const RenderJob& job);

}  // namespace spreadlab::render
