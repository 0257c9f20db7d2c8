#include "app/ui_app.h"

#include <epoxy/gl.h>
// GLFW after epoxy.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "engine/record/snapshot.h"
#include "render/colour_map.h"
#include "render/engine_view/snapshot_view.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/frame_compositor.h"
#include "render/window_context.h"

namespace spreadlab::app {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string default_scene_path() {
  for (const char* name : {"assets/scenes/demo.toml", "assets/scenes/ci.toml"}) {
    if (fs::exists(name)) return name;
#ifdef SPREADLAB_SOURCE_ROOT
    const fs::path p = fs::path(SPREADLAB_SOURCE_ROOT) / name;
    if (fs::exists(p)) return p.string();
#endif
  }
  return "assets/scenes/ci.toml";
}

// ---------------------------------------------------------------- PngWriter

PngWriter::PngWriter() {
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lk(mu_);
    for (;;) {
      cv_.wait(lk, [&] { return quit_ || !q_.empty(); });
      if (q_.empty()) {
        if (quit_) return;
        continue;
      }
      Item it = std::move(q_.front());
      q_.pop_front();
      busy_ = true;
      lk.unlock();
      try {
        render::write_png(it.path, it.w, it.h, it.rgba.data());
        ++written_;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "spreadlab view: %s\n", e.what());
      }
      lk.lock();
      busy_ = false;
      done_cv_.notify_all();
    }
  });
}

PngWriter::~PngWriter() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool PngWriter::push(std::string path, int w, int h, std::vector<uint8_t> rgba, size_t max_queue) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (q_.size() >= max_queue) return false;
    q_.push_back({std::move(path), w, h, std::move(rgba)});
  }
  cv_.notify_all();
  return true;
}

void PngWriter::flush() {
  std::unique_lock<std::mutex> lk(mu_);
  done_cv_.wait(lk, [&] { return q_.empty() && !busy_; });
}

// ---------------------------------------------------------------- ViewApp

namespace {
const char* kColourNames[] = {"size class", "speed", "u_x / U", "clump id", "in a jam"};
const render::ColourMode kColourModes[] = {render::ColourMode::SizeClass, render::ColourMode::Speed,
                                           render::ColourMode::UxOverU, render::ColourMode::ClumpId,
                                           render::ColourMode::InJam};

void set_style(bool light) {
  if (light) ImGui::StyleColorsLight();
  else ImGui::StyleColorsDark();
  ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 0.88f;
}

template <class T>
void tail_into(const std::vector<T>& src, size_t n, std::vector<float>& dst, double scale = 1.0) {
  const size_t k = std::min(n, src.size());
  dst.resize(k);
  for (size_t i = 0; i < k; ++i) dst[i] = static_cast<float>(src[src.size() - k + i] * scale);
}
}  // namespace

ViewApp::ViewApp(ViewAppOptions opt) : opt_(std::move(opt)) {
  render::BackendOptions bo;
  bo.width = opt_.width;
  bo.height = opt_.height;
  bo.title = "spreadlab view";
  bo.visible = opt_.visible;
  bo.vsync = opt_.vsync;
  bo.depth_buffer = false;  // the scene is drawn offscreen (frame_compositor.h)
  ctx_ = render::initialize_backend("glfw", bo);
  win_ = dynamic_cast<render::WindowContext*>(ctx_.get());
  if (!win_) throw std::runtime_error("the glfw backend did not give a window");
  renderer_ = std::make_unique<render::Renderer>();
  compositor_ = std::make_unique<render::FrameCompositor>();
  set_target_fps(opt_.target_fps);
  if (opt_.render_scale) set_render_scale(*opt_.render_scale);
  else set_render_scale_auto(true);
  ropt_.light_background = opt_.light_background;
  show_ui_ = opt_.show_ui;

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the user's folder
  set_style(ropt_.light_background);
  if (!ImGui_ImplGlfw_InitForOpenGL(win_->window(), true) || !ImGui_ImplOpenGL3_Init("#version 330 core"))
    throw std::runtime_error("cannot start Dear ImGui's GLFW/OpenGL3 backends");
  imgui_ = true;

  pending_preset_ = opt_.camera;
  if (opt_.scene) {
    load_scene(*opt_.scene);
  } else {
    const std::string src = opt_.source.empty() ? default_scene_path() : opt_.source;
    if (!load(src)) throw std::runtime_error(last_error_);
  }
  last_frame_ = Clock::now();
}

ViewApp::~ViewApp() {
  engine_.reset();  // stop the engine before the window goes
  writer_.flush();
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  compositor_.reset();
  renderer_.reset();
  ctx_.reset();
}

bool ViewApp::load(const std::string& source) {
  try {
    if (fs::is_directory(source)) {
      std::vector<std::string> snaps = record::list_snapshots(source);
      if (snaps.empty()) throw std::runtime_error(source + ": no snapshots/snap_*.bin to replay");
      engine_.reset();
      frame_.reset();
      replay_paths_ = std::move(snaps);
      replay_dir_ = source;
      replay_index_ = 0;
      replay_loaded_.reset();
      replay_playing_ = false;
      source_label_ = "replay " + source;
      set_replay_index(0);
      pending_preset_ = opt_.camera;
    } else {
      if (!fs::exists(source)) throw std::runtime_error(source + ": no such scene file or run directory");
      const scene::Scene sc = scene::Scene::load(source);
      load_scene(sc);
      source_label_ = source;
    }
    std::snprintf(load_path_, sizeof load_path_, "%s", source.c_str());
    last_error_.clear();
    return true;
  } catch (const std::exception& e) {
    last_error_ = e.what();
    ui_message_ = last_error_;
    return false;
  }
}

void ViewApp::load_scene(const scene::Scene& sc) {
  engine_.reset();
  frame_.reset();
  replay_paths_.clear();
  replay_loaded_.reset();
  engine_ = std::make_unique<EngineThread>(sc, opt_.engine);
  ui_gap_over_D_ = static_cast<float>(sc.num("blade.gap_over_D"));
  ui_speed_ = static_cast<float>(sc.num("blade.speed"));
  ui_steps_per_frame_ = engine_->steps_per_frame();
  source_label_ = sc.source();
  jams_.clear();
  patches_ = {};
  jam_now_ = false;
  pending_preset_ = opt_.camera;
}

void ViewApp::set_replay_index(size_t i) {
  if (replay_paths_.empty()) return;
  replay_index_ = std::min(i, replay_paths_.size() - 1);
}

// ---- engine controls
void ViewApp::set_gap_over_D(double g) {
  ui_gap_over_D_ = static_cast<float>(g);
  if (engine_) engine_->set_gap_over_D(g);
}
void ViewApp::set_speed(double u) {
  ui_speed_ = static_cast<float>(u);
  if (engine_) engine_->set_speed(u);
}
void ViewApp::pause() { if (engine_) engine_->set_running(false); }
void ViewApp::resume() { if (engine_) engine_->set_running(true); }
void ViewApp::single_step(int n) { if (engine_) engine_->single_step(n); }
void ViewApp::reset() {
  if (!engine_) return;
  engine_->reset();
  jams_.clear();
  patches_ = {};
  jam_now_ = false;
}
void ViewApp::set_steps_per_frame(int n) {
  ui_steps_per_frame_ = n;
  if (engine_) engine_->set_steps_per_frame(n);
}
void ViewApp::set_free_run(bool f) { if (engine_) engine_->set_free_run(f); }

std::shared_ptr<const EngineFrame> ViewApp::engine_frame() const { return engine_ ? engine_->latest() : nullptr; }

bool ViewApp::engine_ready() const {
  const auto f = engine_frame();
  return f && f->snap && f->phase != EnginePhase::Building && f->phase != EnginePhase::Failed;
}

double ViewApp::blade_edge_over_D() const {
  const auto f = engine_frame();
  if (!f || !f->snap || !(f->params.D > 0)) return std::numeric_limits<double>::quiet_NaN();
  return f->z_edge / f->params.D;
}

void ViewApp::set_camera_preset(render::CameraPreset p) {
  if (p == render::CameraPreset::FollowBlade) follow_ = true;
  pending_preset_ = p;
}

void ViewApp::set_follow_blade(bool f) {
  follow_ = f;
  follow_offset_ = camera_.target[0] - view_.blade_front_x;
}

// ---- dynamic resolution
void ViewApp::set_render_scale(float s) {
  scale_auto_ = false;
  scale_fixed_ = std::clamp(s, render::kMinFixedRenderScale, 1.f);
}

void ViewApp::set_render_scale_auto(bool a) {
  if (a == scale_auto_) return;
  if (a) scale_ctl_.reset(scale_fixed_);  // start from what is shown now
  else scale_fixed_ = scale_ctl_.scale();  // auto off: keep the scale it had reached
  scale_auto_ = a;
}

void ViewApp::set_target_fps(double fps) {
  if (!(fps > 0)) return;
  target_fps_ = fps;
  scale_ctl_.set_target_ms(1e3 / fps);
}

// ---- output
bool ViewApp::screenshot(const std::string& path) {
  try {
    draw_frame(path, nullptr);
    writer_.flush();
    if (!fs::exists(path)) throw std::runtime_error(path + ": screenshot not written");
    return true;
  } catch (const std::exception& e) {
    last_error_ = e.what();
    return false;
  }
}

std::vector<uint8_t> ViewApp::capture(int& width, int& height) {
  std::vector<uint8_t> out;
  draw_frame("", &out);
  width = fb_w_;
  height = fb_h_;
  return out;
}

void ViewApp::start_recording(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  record_dir_ = dir;
  record_index_ = 0;
  record_dropped_ = 0;
  recording_ = true;
}

void ViewApp::stop_recording() {
  recording_ = false;
  writer_.flush();
}

// ---- frame
const record::Snapshot* ViewApp::current_snapshot() const {
  if (replaying()) return replay_loaded_ ? &replay_snap_ : nullptr;
  return frame_ && frame_->snap ? frame_->snap.get() : nullptr;
}

void ViewApp::update_jams(const EngineFrame& f) {
  jams_.clear();
  jam_now_ = false;
  jam_duration_s_ = 0;
  if (!(f.flow_window > 0) || !(f.params.t0 > 0)) return;
  const size_t min_w = static_cast<size_t>(std::max(1.0, std::ceil(jam_min_over_t0_ * f.params.t0 / f.flow_window - 1e-9)));
  // the windows before the blade moves and the leading zero run (before the flow through the
  // gap starts) are no jam
  if (f.spread_t_start < 0) return;
  size_t first = static_cast<size_t>(std::max(0.0, std::ceil((f.spread_t_start - f.flow_t_begin) / f.flow_window)));
  while (first < f.flow_mass.size() && !(f.flow_mass[first] > 0)) ++first;
  jams_ = live_jams(f.flow_mass, min_w, first);
  if (!jams_.empty() && jams_.back().ongoing && f.phase == EnginePhase::Spread) {
    jam_now_ = true;
    const double t_end_done = f.flow_t_begin + f.flow_window * static_cast<double>(f.flow_mass.size());
    jam_duration_s_ = f.flow_window * static_cast<double>(jams_.back().windows) + std::max(0.0, f.time - t_end_done);
  }
}

void ViewApp::update_patches(const record::Snapshot& s, double x_from) {
  const auto now = Clock::now();
  if (now - last_patch_time_ < std::chrono::seconds(1)) return;
  last_patch_time_ = now;
  patches_ = patch_histogram(s, x_from);
}

void ViewApp::build_view() {
  if (engine_) {
    auto f = engine_->latest();
    if (f != frame_) {
      frame_ = std::move(f);
      update_jams(*frame_);
      tail_into(frame_->flow_mass, 300, plot_flow_, frame_->flow_window > 0 ? 1e3 / frame_->flow_window : 0.0);
      plot_jam_.assign(plot_flow_.size(), 0.f);
      const size_t n = frame_->flow_mass.size(), k = plot_flow_.size();
      for (const LiveJam& j : jams_)
        for (size_t i = j.first; i < j.first + j.windows; ++i)
          if (i + k >= n) plot_jam_[i + k - n] = 1.f;
      tail_into(frame_->wake_px, 300, plot_wake_);
      if (frame_->snap) update_patches(*frame_->snap, frame_->params.x_start);
    }
  } else if (replaying()) {
    if (replay_playing_) {
      replay_clock_ += frame_ms_ * 1e-3 * replay_fps_;
      while (replay_clock_ >= 1.0) {
        replay_clock_ -= 1.0;
        if (replay_index_ + 1 < replay_paths_.size()) ++replay_index_;
        else replay_playing_ = false;
      }
    }
    if (replay_loaded_ != replay_index_) {
      try {
        replay_snap_ = record::read_snapshot(replay_paths_[replay_index_]);
        replay_loaded_ = replay_index_;
        view_key_ = {};
        last_patch_time_ = {};
        double x_from = replay_snap_.blade_x_front;  // the layer starts where the first clump lies
        for (const auto& c : replay_snap_.clumps) x_from = std::min(x_from, c.pos[0]);
        patches_ = patch_histogram(replay_snap_, x_from);
      } catch (const std::exception& e) {
        ui_message_ = e.what();
        replay_loaded_ = replay_index_;
      }
    }
  }
  const record::Snapshot* s = current_snapshot();
  if (!s) {
    view_ = render::SceneView{};
    ++view_serial_;
    view_key_ = {};
    return;
  }
  // rebuilt only when the snapshot or a view option changed
  const ViewKey key{s, colour_, ropt_.show_chains, jam_now_, speed_max_over_U_, jam_now_ ? jam_duration_s_ : 0.0};
  if (key == view_key_) return;
  view_key_ = key;
  render::ViewOptions vo;
  vo.colour = colour_;
  vo.chains = ropt_.show_chains;
  vo.overlay = true;
  vo.jam_active = jam_now_;
  vo.jam_duration_s = jam_duration_s_;
  vo.speed_max_over_U = speed_max_over_U_;
  view_ = render::scene_view_from_snapshot(*s, vo);
  ++view_serial_;
}

void ViewApp::apply_pending_preset() {
  if (!pending_preset_ || !current_snapshot() || fb_h_ <= 0) return;
  const float aspect = static_cast<float>(fb_w_) / static_cast<float>(fb_h_);
  camera_ = render::camera_preset(*pending_preset_, view_, aspect);
  follow_offset_ = camera_.target[0] - view_.blade_front_x;
  pending_preset_.reset();
}

void ViewApp::handle_mouse() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse || fb_h_ <= 0) return;
  const float h = static_cast<float>(fb_h_);
  const bool pan = ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle) ||
                   (ImGui::IsMouseDown(ImGuiMouseButton_Left) && io.KeyShift);
  if (pan) {
    camera_.pan(-io.MouseDelta.x / h, io.MouseDelta.y / h);
    follow_offset_ = camera_.target[0] - view_.blade_front_x;
  } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    camera_.orbit(-io.MouseDelta.x * 0.006f, io.MouseDelta.y * 0.006f);
  }
  if (io.MouseWheel != 0.f) camera_.zoom(std::pow(1.15f, io.MouseWheel));
}

void ViewApp::draw_frame(const std::string& capture_path, std::vector<uint8_t>* capture_out) {
  const auto t_start = Clock::now();
  const double dt_ms = std::chrono::duration<double, std::milli>(t_start - last_frame_).count();
  last_frame_ = t_start;
  if (frames_ > 0) frame_ms_ = frames_ == 1 ? dt_ms : 0.9 * frame_ms_ + 0.1 * dt_ms;
  // The controller learns from the frame just finished, drawn at the scale it chose then; a
  // full-resolution screenshot frame (and its PNG write) would teach it the wrong cost.
  if (frames_ > 0 && scale_auto_ && !skip_scale_sample_) scale_ctl_.update(dt_ms);
  skip_scale_sample_ = false;
  ++frames_;
  if (engine_) engine_->on_frame();

  win_->framebuffer_size(fb_w_, fb_h_);
  build_view();
  apply_pending_preset();
  if (follow_ && current_snapshot()) camera_.target[0] = view_.blade_front_x + follow_offset_;
  ropt_.cut_y = cut_enabled_ && current_snapshot() ? cut_y_over_D_ * static_cast<float>(current_snapshot()->D)
                                                    : std::numeric_limits<float>::infinity();

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  handle_mouse();
  if (show_ui_) draw_ui();
  std::string ui_capture;  // the Screenshot button asked for one this frame
  std::swap(ui_capture, ui_capture_path_);
  ImGui::Render();

  // Screenshots are drawn at full resolution whatever the render scale; recording shows what is shown.
  const bool full_resolution = !capture_path.empty() || !ui_capture.empty();
  scale_drawn_ = full_resolution ? 1.f : scale_auto_ ? scale_ctl_.scale() : scale_fixed_;
  skip_scale_sample_ = full_resolution;
  const auto t_draw = Clock::now();
  const bool drawable = fb_w_ > 0 && fb_h_ > 0;
  if (drawable) {
    const SceneKey key{view_serial_, camera_, ropt_, fb_w_, fb_h_, scale_drawn_};
    if (scene_shown_ != key) {
      scene_shown_.reset();  // until drawn (a throw leaves no stale key)
      compositor_->begin_scene(fb_w_, fb_h_, scale_drawn_);
      renderer_->draw_scene(view_, camera_, ropt_, fb_w_, fb_h_, scale_drawn_);
      scene_shown_ = key;
      ++scene_draws_;
    }
    compositor_->show_scene();  // stretched over the window; the overlay and the UI at full resolution
    renderer_->draw_overlay(view_, ropt_, fb_w_, fb_h_);
  }
  const double d_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_draw).count();
  draw_ms_ = frames_ <= 2 ? d_ms : 0.9 * draw_ms_ + 0.1 * d_ms;
  if (drawable) ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

  const bool want_pixels = !capture_path.empty() || capture_out || !ui_capture.empty() || recording_;
  if (want_pixels && drawable) {
    std::vector<uint8_t> px(static_cast<size_t>(fb_w_) * fb_h_ * 4);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, fb_w_, fb_h_, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
    render::flip_rows(px.data(), fb_w_, fb_h_);
    for (size_t i = 3; i < px.size(); i += 4) px[i] = 255;
    if (!capture_path.empty()) render::write_png(capture_path, fb_w_, fb_h_, px.data());
    if (!ui_capture.empty()) writer_.push(ui_capture, fb_w_, fb_h_, px, 64);
    if (recording_) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06zu.png", record_index_);
      if (writer_.push((fs::path(record_dir_) / name).string(), fb_w_, fb_h_, px)) ++record_index_;
      else ++record_dropped_;
    }
    if (capture_out) *capture_out = std::move(px);
  }
  win_->swap_buffers();
}

bool ViewApp::frame() {
  win_->poll_events();
  if (win_->should_close()) return false;
  draw_frame("", nullptr);
  return true;
}

int ViewApp::run() {
  while (frame()) {
  }
  return 0;
}

// ---------------------------------------------------------------- panels

void ViewApp::draw_ui() {
  panel_controls();
  panel_plots();
}

void ViewApp::panel_controls() {
  // left, below the renderer's overlay text (top left); the legend is top right
  const float top = std::min(0.17f * static_cast<float>(fb_h_), 130.f);
  ImGui::SetNextWindowPos(ImVec2(8, top), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(320, static_cast<float>(fb_h_) - top - 8), ImGuiCond_FirstUseEver);
  ImGui::Begin("spreadlab view");
  const record::Snapshot* s = current_snapshot();
  const double D = s ? s->D : 0.0;

  // source
  if (ImGui::CollapsingHeader("Source", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextWrapped("%s", source_label_.c_str());
    ImGui::SetNextItemWidth(-60);
    const bool enter = ImGui::InputText("##path", load_path_, sizeof load_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if (ImGui::Button("Load") || enter) load(load_path_);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("a scene .toml (live) or a run directory (replay)");
  }

  if (engine_) {
    const auto& f = frame_;
    if (ImGui::CollapsingHeader("Engine", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::TextWrapped("%s", f ? f->status.c_str() : "starting");
      if (f && f->snap) {
        ImGui::ProgressBar(static_cast<float>(f->progress), ImVec2(-1, 0), "blade travel");
        ImGui::Text("t = %.4g s  (t/t0 = %.2f)  step %lld", f->time, f->params.t0 > 0 ? f->time / f->params.t0 : 0.0,
                    static_cast<long long>(f->step));
        ImGui::Text("%zu spheres, %.0f steps/s", f->n_spheres, f->steps_per_second);
      }
      const bool running = engine_->running();
      if (ImGui::Button(running ? "Pause" : "Run ", ImVec2(60, 0))) running ? pause() : resume();
      ImGui::SameLine();
      if (ImGui::Button("Step")) single_step(1);
      ImGui::SameLine();
      if (ImGui::Button("Step x10")) single_step(10);
      ImGui::SameLine();
      if (ImGui::Button("Reset")) reset();
      bool fr = engine_->free_run();
      if (ImGui::Checkbox("as fast as possible", &fr)) set_free_run(fr);
      if (!fr && ImGui::SliderInt("steps/frame", &ui_steps_per_frame_, 1, 1000, "%d", ImGuiSliderFlags_Logarithmic))
        set_steps_per_frame(ui_steps_per_frame_);
    }
    if (ImGui::CollapsingHeader("Blade", ImGuiTreeNodeFlags_DefaultOpen)) {
      if (ImGui::SliderFloat("gap delta/D", &ui_gap_over_D_, 0.5f, 6.f, "%.2f")) set_gap_over_D(ui_gap_over_D_);
      if (ImGui::SliderFloat("speed m/s", &ui_speed_, 0.005f, 0.5f, "%.3f", ImGuiSliderFlags_Logarithmic))
        set_speed(ui_speed_);
      if (f && f->snap && f->params.D > 0) {
        ImGui::Text("edge now %.3f D (target %.2f D)", f->z_edge / f->params.D, f->gap_target / f->params.D);
        ImGui::Text("front x = %.1f D, speed %.3f m/s", f->snap->blade_x_front / f->params.D, f->blade_speed);
      }
    }
  } else if (replaying()) {
    if (ImGui::CollapsingHeader("Replay", ImGuiTreeNodeFlags_DefaultOpen)) {
      int idx = static_cast<int>(replay_index_);
      if (ImGui::SliderInt("snapshot", &idx, 0, static_cast<int>(replay_paths_.size()) - 1))
        set_replay_index(static_cast<size_t>(idx));
      ImGui::Checkbox("play", &replay_playing_);
      ImGui::SameLine();
      float fps = static_cast<float>(replay_fps_);
      ImGui::SetNextItemWidth(120);
      if (ImGui::SliderFloat("snapshots/s", &fps, 1.f, 60.f, "%.0f")) replay_fps_ = fps;
      if (s && s->D > 0)
        ImGui::Text("t = %.4g s (t/t0 = %.2f), gap %.2f D", s->time, s->t0 > 0 ? s->time / s->t0 : 0.0, s->gap / s->D);
    }
  }

  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
    int cm = 0;
    for (int i = 0; i < 5; ++i)
      if (kColourModes[i] == colour_) cm = i;
    if (ImGui::Combo("colour", &cm, kColourNames, 5)) colour_ = kColourModes[cm];
    if (colour_ == render::ColourMode::Speed) ImGui::SliderFloat("max |v|/U", &speed_max_over_U_, 0.1f, 5.f, "%.1f");
    ImGui::Checkbox("force chains", &ropt_.show_chains);
    if (ropt_.show_chains) {
      float pct = ropt_.chain_fraction * 100.f;
      if (ImGui::SliderFloat("strongest %", &pct, 1.f, 100.f, "%.0f %%")) ropt_.chain_fraction = pct / 100.f;
    }
    ImGui::Checkbox("cut-away y", &cut_enabled_);
    if (cut_enabled_) {
      ImGui::SameLine();
      const float wmax = s && D > 0 ? static_cast<float>(s->width / D) : 10.f;
      ImGui::SetNextItemWidth(-1);
      ImGui::SliderFloat("##cut", &cut_y_over_D_, 0.f, wmax, "y < %.1f D");
    }
    if (ImGui::Checkbox("light background (projector)", &ropt_.light_background)) set_style(ropt_.light_background);
    ImGui::Text("camera:");
    ImGui::SameLine();
    if (ImGui::Button("gap side")) set_camera_preset(render::CameraPreset::GapCloseUp);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("side view of the gap");
    ImGui::SameLine();
    if (ImGui::Button("layer top")) set_camera_preset(render::CameraPreset::Top);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("top view of the layer");
    ImGui::SameLine();
    if (ImGui::Button("side")) set_camera_preset(render::CameraPreset::Side);
    ImGui::SameLine();
    if (ImGui::Button("3D")) set_camera_preset(render::CameraPreset::Oblique);
    bool fol = follow_;
    if (ImGui::Checkbox("follow the blade", &fol)) set_follow_blade(fol);
    ImGui::TextDisabled("drag: orbit, right/shift-drag: pan, wheel: zoom");
  }

  if (ImGui::CollapsingHeader("Output", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Button("Screenshot")) {
      char name[64];
      std::snprintf(name, sizeof name, "spreadlab-view-%03d.png", screenshot_count_++);
      ui_capture_path_ = name;
      ui_message_ = std::string("saved ") + name;
    }
    ImGui::SameLine();
    if (!recording_) {
      if (ImGui::Button("Record")) start_recording("spreadlab-frames");
    } else {
      if (ImGui::Button("Stop recording")) stop_recording();
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(0.9f, 0.2f, 0.2f, 1), "REC %zu", record_index_);
    }
    if (recording_ && record_dropped_ > 0) ImGui::Text("%zu frames dropped (disk slower than the window)", record_dropped_);
    if (!ui_message_.empty()) ImGui::TextWrapped("%s", ui_message_.c_str());
  }
  panel_resolution();
  const auto& st = renderer_->last_stats();
  ImGui::Separator();
  ImGui::Text("frame %.1f ms (%.1f fps), %dx%d", frame_ms_, frame_ms_ > 0 ? 1000.0 / frame_ms_ : 0.0, fb_w_, fb_h_);
  ImGui::Text("%zu spheres, %zu chains drawn", st.spheres, st.chains_drawn);
  ImGui::End();
}

void ViewApp::panel_resolution() {
  if (!ImGui::CollapsingHeader("Resolution", ImGuiTreeNodeFlags_DefaultOpen)) return;
  bool a = scale_auto_;
  if (ImGui::Checkbox("auto", &a)) set_render_scale_auto(a);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("draw the 3-D scene smaller when frames are slower than the target");
  ImGui::SameLine();
  if (scale_auto_) {
    float fps = static_cast<float>(target_fps_);
    ImGui::SetNextItemWidth(-90);
    if (ImGui::SliderFloat("target fps", &fps, 5.f, 60.f, "%.0f")) set_target_fps(fps);
  } else {
    float s = scale_fixed_;
    ImGui::SetNextItemWidth(-90);
    if (ImGui::SliderFloat("scale", &s, render::kMinFixedRenderScale, 1.f, "%.2f")) set_render_scale(s);
  }
  ImGui::Text("scene at %.2f: %dx%d (panels %dx%d)", scale_drawn_, render::scaled_pixels(fb_w_, scale_drawn_),
              render::scaled_pixels(fb_h_, scale_drawn_), fb_w_, fb_h_);
}

void ViewApp::panel_plots() {
  const ImVec2 size(420, 420);  // bottom right
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(fb_w_) - size.x - 8, std::max(8.f, static_cast<float>(fb_h_) - size.y - 8)),
                          ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(size, ImGuiCond_FirstUseEver);
  ImGui::Begin("Live plots");
  const float w = -1.f;
  if (engine_) {
    // the jam indicator
    if (jam_now_) {
      const double t0 = frame_ && frame_->params.t0 > 0 ? frame_->params.t0 : 1.0;
      ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.15f, 0.1f, 1));
      char label[96];
      std::snprintf(label, sizeof label, "JAM  (%.2f t0)###jam", jam_duration_s_ / t0);
      ImGui::Button(label, ImVec2(-1, 30));
      ImGui::PopStyleColor();
    } else {
      ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.15f, 0.55f, 0.25f, 1));
      const bool flowing = frame_ && frame_->phase == EnginePhase::Spread;
      ImGui::Button(flowing ? "flowing###jam" : "(no spreading)###jam", ImVec2(-1, 30));
      ImGui::PopStyleColor();
    }
    ImGui::SliderFloat("jam: zero flow for", &jam_min_over_t0_, 0.01f, 0.5f, "%.2f t0");
    size_t done = 0;
    for (const auto& j : jams_)
      if (!j.ongoing) ++done;
    ImGui::Text("%zu jams so far", done);
    if (!jams_.empty() && frame_) {
      const LiveJam& j = jams_.back();
      const double t0 = frame_->params.t0 > 0 ? frame_->params.t0 : 1.0;
      ImGui::SameLine();
      ImGui::Text("  last: t = %.2f t0, %.2f t0 long", (frame_->flow_t_begin + j.first * frame_->flow_window) / t0,
                  j.windows * frame_->flow_window / t0);
    }
    const float flow_now = plot_flow_.empty() ? 0.f : plot_flow_.back();
    ImGui::Text("mass flow through the gap (g/s), now %.3g", flow_now);
    ImGui::PlotLines("##flow", plot_flow_.data(), static_cast<int>(plot_flow_.size()), 0, nullptr, 0.f, FLT_MAX,
                     ImVec2(w, 70));
    ImGui::TextUnformatted("jams (red: zero-flow windows of a jam)");
    ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImVec4(0.9f, 0.2f, 0.15f, 1));
    ImGui::PlotHistogram("##jams", plot_jam_.data(), static_cast<int>(plot_jam_.size()), 0, nullptr, 0.f, 1.f,
                         ImVec2(w, 24));
    ImGui::PopStyleColor();
    ImGui::Text("wake momentum p_x / (m0 U), now %.3g", plot_wake_.empty() ? 0.f : plot_wake_.back());
    ImGui::PlotLines("##wake", plot_wake_.data(), static_cast<int>(plot_wake_.size()), 0, nullptr, FLT_MAX, FLT_MAX,
                     ImVec2(w, 60));
  }
  ImGui::Text("empty-patch lengths so far: %d patches, longest %.0f D", patches_.n_patches, patches_.longest_over_D);
  ImGui::PlotHistogram("##patches", patches_.counts.data(), static_cast<int>(patches_.counts.size()), 0, nullptr, 0.f,
                       FLT_MAX, ImVec2(w, 60));
  ImGui::TextDisabled("bins of 1 D from 2 D%s%s", patches_.note.empty() ? "" : "; ", patches_.note.c_str());
  ImGui::End();
}

}  // namespace spreadlab::app
