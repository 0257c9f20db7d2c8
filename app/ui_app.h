// ViewApp: the `spreadlab view` window (GLFW + Dear ImGui) over a live engine (EngineThread)
// or a replayed run directory. Everything the panels do is also an API call, so tests and
// scripts can drive it without a mouse:
//   ViewApp app({.scene = sc});            // opens the window, starts the engine thread
//   while (!app.engine_ready()) app.frame();
//   app.set_gap_over_D(3.0);              // the blade edge moves to 3 D in the running engine
//   app.screenshot("shot.png");           // draws a frame and writes it (UI included)
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/ui_engine.h"
#include "engine/record/snapshot.h"
#include "engine/scene/scene.h"
#include "render/camera.h"
#include "render/render_scale.h"
#include "render/renderer.h"
#include "render/scene_view.h"

namespace spreadlab::render {
class WindowContext;
class GlContext;
class FrameCompositor;
}  // namespace spreadlab::render

namespace spreadlab::app {

struct ViewAppOptions {
  std::string source;                  // scene .toml or run directory; "" with no scene: default scene
  std::optional<scene::Scene> scene;   // a scene given directly (wins over source)
  int width = 1280, height = 720;
  bool visible = true;
  bool vsync = false;
  bool light_background = false;
  bool show_ui = true;
  EngineOptions engine;
  render::CameraPreset camera = render::CameraPreset::GapCloseUp;
  // Dynamic resolution of the 3-D scene (render_scale.h): nullopt = auto, chosen each frame
  // toward target_fps; a number = that fixed fraction of the window size (1: full resolution).
  std::optional<float> render_scale;
  double target_fps = 24.0;  // aims above 20 fps: the auto scale hovers around its target
};

// The default scene: assets/scenes/demo.toml if present, else ci.toml (cwd, then the source tree).
std::string default_scene_path();

// PNG files written on a background thread (recording must not stall the window).
class PngWriter {
 public:
  PngWriter();
  ~PngWriter();  // writes what is queued, then stops
  // Queues an RGBA top-down image; false (dropped) when `max_queue` images wait already.
  bool push(std::string path, int w, int h, std::vector<uint8_t> rgba, size_t max_queue = 8);
  void flush();  // waits until the queue is written
  size_t written() const { return written_; }

 private:
  struct Item {
    std::string path;
    int w, h;
    std::vector<uint8_t> rgba;
  };
  std::mutex mu_;
  std::condition_variable cv_, done_cv_;
  std::deque<Item> q_;
  bool quit_ = false, busy_ = false;
  std::atomic<size_t> written_{0};
  std::thread thread_;
};

class ViewApp {
 public:
  explicit ViewApp(ViewAppOptions opt);  // throws std::runtime_error without a display
  ~ViewApp();
  ViewApp(const ViewApp&) = delete;
  ViewApp& operator=(const ViewApp&) = delete;

  // Polls events and draws one frame (3D view + UI). False once the window wants to close.
  bool frame();
  // Frames until the window is closed; returns the exit status.
  int run();

  // --- source ---
  // A scene file (.toml) starts a live engine; a run directory replays its snapshots.
  // Returns false (and sets last_error) on bad input.
  bool load(const std::string& source);
  void load_scene(const scene::Scene& sc);
  bool replaying() const { return !replay_paths_.empty(); }
  size_t replay_count() const { return replay_paths_.size(); }
  size_t replay_index() const { return replay_index_; }
  void set_replay_index(size_t i);
  void set_replay_playing(bool p) { replay_playing_ = p; }

  // --- engine controls (live) ---
  void set_gap_over_D(double g);
  void set_speed(double u);          // m/s
  void pause();
  void resume();
  void single_step(int n = 1);
  void reset();
  void set_steps_per_frame(int n);
  void set_free_run(bool f);
  bool engine_ready() const;         // a session is stepping (bed built)
  std::shared_ptr<const EngineFrame> engine_frame() const;
  EngineThread* engine() { return engine_.get(); }
  double blade_edge_over_D() const;  // the engine's blade edge height now / D (NaN while building)

  // --- view ---
  void set_colour_mode(render::ColourMode m) { colour_ = m; }
  void set_camera_preset(render::CameraPreset p);
  void set_follow_blade(bool f);
  void set_cut_y_over_D(std::optional<double> c) { cut_enabled_ = c.has_value(); if (c) cut_y_over_D_ = float(*c); }
  void set_light_background(bool b) { ropt_.light_background = b; }
  void set_chain_fraction(float f) { ropt_.chain_fraction = f; }
  void set_show_chains(bool b) { ropt_.show_chains = b; }
  void set_show_ui(bool b) { show_ui_ = b; }
  render::Camera& camera() { return camera_; }
  const render::SceneView& last_view() const { return view_; }
  const render::RenderOptions& render_options() const { return ropt_; }
  const render::FrameStats& render_stats() const { return renderer_->last_stats(); }
  // Dynamic resolution: the scene is drawn at a fraction of the window and stretched over it;
  // the overlay and the panels stay at full resolution. Screenshots are drawn at scale 1.
  void set_render_scale(float s);           // fixed (clamped to [0.25, 1]); turns auto off
  void set_render_scale_auto(bool a);       // auto: toward the target frame rate
  void set_target_fps(double fps);
  bool render_scale_auto() const { return scale_auto_; }
  float render_scale() const { return scale_drawn_; }  // the scale the last frame was drawn at
  double target_fps() const { return target_fps_; }
  const render::RenderScaleController& render_scale_controller() const { return scale_ctl_; }

  // --- output ---
  // Draws a frame at full resolution (scale 1 whatever the render scale) and writes it (UI
  // included) as PNG; false and last_error on failure.
  bool screenshot(const std::string& path);
  // Draws a frame and returns it as shown (at the render scale) as RGBA rows top to bottom.
  std::vector<uint8_t> capture(int& width, int& height);
  // dir/frame_000000.png, ... one per frame, as shown (window size, at the render scale: drawing
  // each at scale 1 would slow the window while it records)
  void start_recording(const std::string& dir);
  void stop_recording();
  bool recording() const { return recording_; }
  size_t recorded_frames() const { return record_index_; }

  // --- measurements ---
  double frame_ms() const { return frame_ms_; }  // wall time between frames, smoothed
  double draw_ms() const { return draw_ms_; }    // CPU time of the 3D draw, smoothed
  int64_t frames() const { return frames_; }
  // 3-D scene draws: a frame whose scene (view, camera, options, size, scale) is the last one's
  // shows the last image again (a paused, untouched window costs only the UI then).
  int64_t scene_draws() const { return scene_draws_; }
  int width() const { return fb_w_; }
  int height() const { return fb_h_; }
  const std::string& last_error() const { return last_error_; }
  bool jam_now() const { return jam_now_; }

 private:
  void build_view();
  void draw_ui();
  void panel_controls();
  void panel_plots();
  void panel_resolution();
  void handle_mouse();
  void update_jams(const EngineFrame& f);
  void update_patches(const record::Snapshot& s, double x_from);
  void draw_frame(const std::string& capture_path, std::vector<uint8_t>* capture_out);
  void apply_pending_preset();
  const record::Snapshot* current_snapshot() const;

  ViewAppOptions opt_;
  std::unique_ptr<render::GlContext> ctx_;
  render::WindowContext* win_ = nullptr;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::FrameCompositor> compositor_;
  bool imgui_ = false;

  // source
  std::unique_ptr<EngineThread> engine_;
  std::shared_ptr<const EngineFrame> frame_;   // the engine frame drawn last
  std::vector<std::string> replay_paths_;
  std::string replay_dir_;
  size_t replay_index_ = 0;
  std::optional<size_t> replay_loaded_;
  record::Snapshot replay_snap_;
  bool replay_playing_ = false;
  double replay_fps_ = 10, replay_clock_ = 0;
  std::string source_label_;

  // view
  render::SceneView view_;
  uint64_t view_serial_ = 0;  // increases whenever view_ is rebuilt
  struct SceneKey {           // what the image of the scene depends on
    uint64_t view_serial = 0;
    render::Camera camera;
    render::RenderOptions options;
    int width = 0, height = 0;
    float scale = 0;
    bool operator==(const SceneKey&) const = default;
  };
  std::optional<SceneKey> scene_shown_;  // what the compositor's scene texture holds
  int64_t scene_draws_ = 0;
  struct ViewKey {
    const record::Snapshot* snap = nullptr;
    render::ColourMode colour{};
    bool chains = false, jam = false;
    float speed_max = 0;
    double jam_s = 0;
    bool operator==(const ViewKey&) const = default;
  } view_key_;
  render::RenderOptions ropt_;
  render::Camera camera_;
  std::optional<render::CameraPreset> pending_preset_;
  bool follow_ = false;
  float follow_offset_ = 0.f;
  render::ColourMode colour_ = render::ColourMode::SizeClass;
  bool cut_enabled_ = false;
  float cut_y_over_D_ = 5.f;
  bool show_ui_ = true;
  float speed_max_over_U_ = 2.f;

  // controls mirrored in the UI
  float ui_gap_over_D_ = 2.f, ui_speed_ = 0.08f;
  int ui_steps_per_frame_ = 20;
  char load_path_[512] = {};

  // jams and plots
  float jam_min_over_t0_ = 0.05f;
  bool jam_now_ = false;
  double jam_duration_s_ = 0;
  std::vector<LiveJam> jams_;
  std::vector<float> plot_flow_, plot_jam_, plot_wake_;
  PatchHistogram patches_;
  std::chrono::steady_clock::time_point last_patch_time_{};
  uint64_t last_patch_serial_ = 0;

  // output
  PngWriter writer_;
  bool recording_ = false;
  std::string record_dir_;
  size_t record_index_ = 0, record_dropped_ = 0;
  int screenshot_count_ = 0;
  std::string ui_message_, ui_capture_path_;

  // dynamic resolution
  render::RenderScaleController scale_ctl_;
  bool scale_auto_ = true;
  float scale_fixed_ = 1.f;
  double target_fps_ = 24.0;
  float scale_drawn_ = 1.f;
  bool skip_scale_sample_ = false;  // the last frame was a full-resolution screenshot

  // measurements
  std::chrono::steady_clock::time_point last_frame_{};
  double frame_ms_ = 0, draw_ms_ = 0;
  int64_t frames_ = 0;
  int fb_w_ = 0, fb_h_ = 0;
  std::string last_error_;
};

}  // namespace spreadlab::app
