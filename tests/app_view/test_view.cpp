// The `spreadlab view` window driven through its own API (no mouse) on a tiny CI scene:
// frames with the engine running, the gap and speed sliders reaching the engine, pause / step /
// reset, screenshots checked pixel by pixel, recording, replay of a run directory, and a few
// hundred frames without growth. Needs an X display: starts Xvfb itself when DISPLAY is unset.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "app/ui_app.h"
#include "app/ui_engine.h"
#include "engine/record/session.h"
#include "engine/scene/scene.h"
#include "render/colour_map.h"
#include "render/engine_view/snapshot_view.h"
#include "render/image_io.h"
#include "../pixels.h"

namespace fs = std::filesystem;
using namespace spreadlab;
using namespace spreadlab::app;
using spreadlab::test::Image;
using spreadlab::test::near;
using spreadlab::test::shade_of;
using spreadlab::test::to8;
using Clock = std::chrono::steady_clock;

namespace {

// ---- an X server for the test process
class XvfbEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* d = std::getenv("DISPLAY");
    if (d && *d) return;
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::close(fds[0]);
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) {
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
      }
      const std::string fd = std::to_string(fds[1]);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1600x1000x24", "-nolisten", "tcp",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string num;
    char c;
    while (::read(fds[0], &c, 1) == 1 && c != '\n') num += c;
    ::close(fds[0]);
    ASSERT_FALSE(num.empty()) << "Xvfb did not start (is the xvfb package installed?)";
    ::setenv("DISPLAY", (":" + num).c_str(), 1);
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }

 private:
  pid_t pid_ = -1;
};
const auto* const g_xvfb = ::testing::AddGlobalTestEnvironment(new XvfbEnvironment);

scene::Scene tiny_scene() {
  scene::Scene sc = scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml");
  sc.set("powder.clumps=60");
  sc.set("run.layer_length_over_D=4");
  sc.set("blade.gap_over_D=2.0");  // the tests check heights against it
  sc.set(std::string("bed.cache_dir=\"") + SPREADLAB_TEST_BED_CACHE + "\"");
  return sc;
}

ViewAppOptions tiny_options(int w = 800, int h = 500) {
  ViewAppOptions o;
  o.scene = tiny_scene();
  o.width = w;
  o.height = h;
  o.engine.free_run = true;
  o.engine.threads = 1;
  return o;
}

std::string tmp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spreadlab_test_view_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

// Frames until `done()` or the timeout; true when done.
bool frames_until(ViewApp& app, const std::function<bool()>& done, double timeout_s = 240) {
  const auto t0 = Clock::now();
  while (!done()) {
    app.frame();
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) return false;
  }
  return true;
}

bool in_phase(ViewApp& app, EnginePhase p) {
  const auto f = app.engine_frame();
  return f && f->phase == p;
}

// The scene in an image of the whole window: the background is the most common pixel, the
// blade's near face shows the blade colour, most heap sphere centres show a size-class colour.
void expect_scene_pixels(const Image& img, ViewApp& app) {
  const render::SceneView& v = app.last_view();
  const render::Camera& cam = app.camera();
  const auto bg = to8(app.render_options().background());
  size_t n_bg = 0;
  for (int y = 0; y < img.h; ++y)
    for (int x = 0; x < img.w; ++x) n_bg += near(img.at(x, y), bg, 1);
  EXPECT_GT(n_bg, size_t(img.w) * img.h / 5) << "background pixels";

  // blade: the middle of its near face, above the heap
  const render::Box* blade = nullptr;
  for (const auto& b : v.boxes)
    if (!b.wireframe && b.colour == render::kBladeColour) blade = &b;
  ASSERT_NE(blade, nullptr);
  float x, y;
  ASSERT_TRUE(cam.project({0.5f * (blade->lo[0] + blade->hi[0]), blade->lo[1],
                           blade->lo[2] + 0.6f * (blade->hi[2] - blade->lo[2])},
                          img.w, img.h, x, y));
  EXPECT_TRUE(shade_of(img.at(int(x), int(y)), render::kBladeColour, 0.08f))
      << "blade pixel at " << x << "," << y << ": " << img.at(int(x), int(y))[0] << " " << img.at(int(x), int(y))[1]
      << " " << img.at(int(x), int(y))[2];
  EXPECT_NEAR(blade->lo[2] / app.engine_frame()->params.D, 2.0, 0.01) << "blade edge at the gap";

  // particles: the pixel at a sphere's projected centre shows a size-class colour (it or one
  // in front of it), for most spheres of the heap in front of the blade
  const render::ColourLut lut = render::make_lut(render::ColourMode::SizeClass);
  int hits = 0, total = 0;
  for (const auto& s : v.spheres) {
    if (s.centre[0] < v.blade_front_x + s.radius) continue;  // the heap, not under the blade
    if (!cam.project(s.centre, img.w, img.h, x, y)) continue;
    ++total;
    const auto p = img.at(int(x), int(y));
    for (int k = 0; k < lut.count && k < 6; ++k)
      if (shade_of(p, lut.colours[size_t(k)], 0.1f)) {
        ++hits;
        break;
      }
  }
  ASSERT_GT(total, 20);
  EXPECT_GT(hits, total * 2 / 3) << hits << "/" << total << " heap sphere centres in a class colour";
}

// How many of a grid of pixels over the controls panel (top left) differ between two frames.
double panel_area_differs(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w) {
  size_t differ = 0, n = 0;
  for (int yy = 150; yy < 400; yy += 4)
    for (int xx = 20; xx < 320; xx += 4) {
      const size_t i = (size_t(yy) * w + xx) * 4;
      ++n;
      differ += std::abs(int(a[i]) - int(b[i])) + std::abs(int(a[i + 1]) - int(b[i + 1])) > 6;
    }
  return double(differ) / double(n);
}

long rss_kb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, rss = 0;
  f >> pages >> rss;
  return rss * (::sysconf(_SC_PAGESIZE) / 1024);
}

}  // namespace

// ---- pure helpers (no window)

TEST(LiveJams, ZeroRunsAtLeastTheMinimumLengthAndTheOngoingOne) {
  const std::vector<double> m = {0, 0, 1, 0, 0, 0, 2, 0, 3, 0, 0};
  const auto j = live_jams(m, 2, 2);  // the leading zeros are skipped
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].first, 3u);
  EXPECT_EQ(j[0].windows, 3u);
  EXPECT_FALSE(j[0].ongoing);
  EXPECT_EQ(j[1].first, 9u);
  EXPECT_EQ(j[1].windows, 2u);
  EXPECT_TRUE(j[1].ongoing);
  EXPECT_EQ(live_jams(m, 1, 0).size(), 4u);
  EXPECT_TRUE(live_jams({}, 1).empty());
}

TEST(PatchHistogramLive, EmptyLayerBehindTheBladeIsOnePatchPerEmptyStretch) {
  record::Snapshot s;
  s.D = 45e-6;
  s.width = 10 * s.D;
  s.gap = 2 * s.D;
  s.blade_thickness = 4 * s.D;
  s.blade_x_front = 40 * s.D;  // back face at 36 D
  // a dense layer from 0 to 36 D except an empty stretch [10 D, 16 D)
  for (double x = 0.25; x < 36; x += 0.5)
    for (double y = 0.25; y < 10; y += 0.5) {
      if (x >= 10 && x < 16) continue;
      record::Snapshot::Clump c{};
      c.pos[0] = x * s.D;
      c.pos[1] = y * s.D;
      c.pos[2] = 0.5 * s.D;
      c.d_v = static_cast<float>(0.6 * s.D);
      s.clumps.push_back(c);
    }
  const PatchHistogram h = patch_histogram(s, 0.0);
  EXPECT_EQ(h.n_patches, 1) << h.note;
  EXPECT_GE(h.longest_over_D, 4.0);
  EXPECT_LE(h.longest_over_D, 8.0);
  s.gap = 0.9 * s.D;  // at the critical gap: no histogram, a note
  EXPECT_EQ(patch_histogram(s, 0.0).n_patches, 0);
  EXPECT_FALSE(patch_histogram(s, 0.0).note.empty());
}

// ---- the window

TEST(ViewApp, OpensTheCiSceneAndDrawsFramesWhileTheEngineRuns) {
  ViewApp app(tiny_options());
  EXPECT_EQ(app.width(), 0);  // nothing drawn yet
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_ready(); })) << app.engine_frame()->status;
  const int64_t s0 = app.engine_frame()->step;
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_frame()->step > s0 + 50; }, 60));
  EXPECT_GT(app.frames(), 2);
  EXPECT_EQ(app.width(), 800);
  EXPECT_EQ(app.height(), 500);
  EXPECT_GT(app.frame_ms(), 0.0);
  EXPECT_GT(app.last_view().spheres.size(), 60u);  // every sphere of every clump
  EXPECT_EQ(app.last_view().spheres.size(), app.engine_frame()->n_spheres);
}

TEST(ViewApp, GapSliderMovesTheBladeEdgeToTheNewHeightInTheEngine) {
  ViewApp app(tiny_options());
  app.set_speed(0.01);  // slow blade: the run lasts while the gap changes
  ASSERT_TRUE(frames_until(app, [&] { return in_phase(app, EnginePhase::Spread); })) << app.engine_frame()->status;
  EXPECT_NEAR(app.blade_edge_over_D(), 2.0, 1e-6);  // the scene's gap, reached by the lift
  app.set_gap_over_D(3.0);
  // the command reaches the engine at once (next publish) ...
  ASSERT_TRUE(frames_until(app, [&] {
    const auto f = app.engine_frame();
    return std::fabs(f->gap_target / f->params.D - 3.0) < 1e-9;
  }, 30));
  // ... and the edge moves there (at the lift speed) while the blade keeps moving
  const double x0 = app.engine_frame()->snap->blade_x_front;
  ASSERT_TRUE(frames_until(app, [&] { return std::fabs(app.blade_edge_over_D() - 3.0) < 1e-6; }, 120))
      << "edge at " << app.blade_edge_over_D() << " D";
  EXPECT_GT(app.engine_frame()->snap->blade_x_front, x0);
  EXPECT_TRUE(in_phase(app, EnginePhase::Spread));
  // the snapshot the renderer draws carries the new gap: the blade box's lower face
  app.frame();
  EXPECT_NEAR(app.last_view().blade_edge_z / app.engine_frame()->params.D, 3.0, 0.05);
  // and back down
  app.set_gap_over_D(1.5);
  ASSERT_TRUE(frames_until(app, [&] { return std::fabs(app.blade_edge_over_D() - 1.5) < 1e-6; }, 120))
      << "edge at " << app.blade_edge_over_D() << " D";
}

TEST(ViewApp, SpeedSliderAppliesToTheMovingBlade) {
  ViewApp app(tiny_options());
  app.set_speed(0.02);
  ASSERT_TRUE(frames_until(app, [&] { return in_phase(app, EnginePhase::Spread); }));
  EXPECT_NEAR(app.engine_frame()->blade_speed, 0.02, 1e-12);
  app.set_speed(0.05);
  ASSERT_TRUE(frames_until(app, [&] { return std::fabs(app.engine_frame()->blade_speed - 0.05) < 1e-12; }, 30));
}

TEST(ViewApp, PauseSingleStepAndReset) {
  ViewApp app(tiny_options());
  app.set_speed(0.01);
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_ready() && app.engine_frame()->step > 20; }));
  app.pause();
  for (int i = 0; i < 5; ++i) app.frame();  // a chunk in flight may still land
  const int64_t s0 = app.engine_frame()->step;
  for (int i = 0; i < 10; ++i) app.frame();
  EXPECT_EQ(app.engine_frame()->step, s0) << "paused, yet stepping";
  app.single_step(7);
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_frame()->step == s0 + 7; }, 30));
  for (int i = 0; i < 5; ++i) app.frame();
  EXPECT_EQ(app.engine_frame()->step, s0 + 7);
  // paced mode: steps per frame
  app.set_free_run(false);
  app.set_steps_per_frame(3);
  app.resume();
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_frame()->step >= s0 + 7 + 30; }, 60));
  // reset: a new session from the cached bed, back at step 0
  const uint64_t gen = app.engine_frame()->generation;
  app.pause();
  app.reset();
  ASSERT_TRUE(frames_until(app, [&] {
    const auto f = app.engine_frame();
    return f->generation > gen && app.engine_ready();
  }, 60));
  EXPECT_EQ(app.engine_frame()->step, 0);
}

TEST(ViewApp, ScreenshotShowsBackgroundParticlesBladeAndTheUi) {
  ViewApp app(tiny_options(960, 540));
  app.set_speed(0.01);
  ASSERT_TRUE(frames_until(app, [&] { return in_phase(app, EnginePhase::Spread); }));
  app.pause();
  app.set_show_chains(false);
  app.set_camera_preset(render::CameraPreset::Side);
  for (int i = 0; i < 3; ++i) app.frame();

  const std::string dir = tmp_dir("shot");
  // without the panels: the scene alone
  app.set_show_ui(false);
  ASSERT_TRUE(app.screenshot(dir + "/scene.png")) << app.last_error();
  Image img;
  img.px = render::read_png(dir + "/scene.png", img.w, img.h);
  ASSERT_EQ(img.w, 960);
  ASSERT_EQ(img.h, 540);
  expect_scene_pixels(img, app);

  // with the panels: the controls window covers the top-left corner
  app.set_show_ui(true);
  int w2, h2;
  app.capture(w2, h2);  // the first UI frame lays the windows out
  const std::vector<uint8_t> with_ui = app.capture(w2, h2);
  ASSERT_EQ(w2, img.w);
  EXPECT_GT(panel_area_differs(with_ui, img.px, w2), 0.5) << "the controls panel is not drawn";
  ASSERT_TRUE(app.screenshot(dir + "/ui.png"));
  EXPECT_GT(fs::file_size(dir + "/ui.png"), 1000u);
  // a light background for projectors
  app.set_show_ui(false);
  app.set_light_background(true);
  int w3, h3;
  const std::vector<uint8_t> light = app.capture(w3, h3);
  EXPECT_GT(int(light[0]) + light[1] + light[2], 3 * 200);
}

TEST(ViewApp, AFixedRenderScaleBelowOneStillDrawsTheSceneAtTheWindowsSize) {
  ViewAppOptions o = tiny_options(960, 540);
  o.render_scale = 0.5f;
  ViewApp app(o);
  EXPECT_FALSE(app.render_scale_auto());
  app.set_speed(0.01);
  ASSERT_TRUE(frames_until(app, [&] { return in_phase(app, EnginePhase::Spread); }));
  app.pause();
  app.set_show_chains(false);
  app.set_camera_preset(render::CameraPreset::Side);
  app.set_show_ui(false);
  for (int i = 0; i < 3; ++i) app.frame();

  // what the window shows: the scene drawn at 480x270, stretched over 960x540
  Image img;
  img.px = app.capture(img.w, img.h);
  EXPECT_FLOAT_EQ(app.render_scale(), 0.5f);
  ASSERT_EQ(img.w, 960);
  ASSERT_EQ(img.h, 540);
  ASSERT_EQ(img.px.size(), size_t(960) * 540 * 4);
  expect_scene_pixels(img, app);

  // the panels are drawn over it at full resolution
  app.set_show_ui(true);
  int w2, h2;
  app.capture(w2, h2);  // the first UI frame lays the windows out
  const std::vector<uint8_t> with_ui = app.capture(w2, h2);
  ASSERT_EQ(w2, 960);
  EXPECT_GT(panel_area_differs(with_ui, img.px, w2), 0.5) << "the controls panel is not drawn";
  // the UI text is sharp: in the panel, many neighbouring pixels differ by more than a 2x
  // bilinear stretch allows (it halves a one-pixel step of the glyphs at most)
  int steps = 0;
  for (int yy = 150; yy < 400; ++yy)
    for (int xx = 20; xx < 300; ++xx) {
      const size_t i = (size_t(yy) * w2 + xx) * 4;
      steps += std::abs(int(with_ui[i]) - int(with_ui[i + 4])) > 150;
    }
  EXPECT_GT(steps, 200) << "no sharp edges in the panel";

  // a screenshot is drawn at full resolution, then the window goes back to its scale
  const std::string dir = tmp_dir("scaled");
  app.set_show_ui(false);
  ASSERT_TRUE(app.screenshot(dir + "/full.png")) << app.last_error();
  EXPECT_FLOAT_EQ(app.render_scale(), 1.f);
  Image full;
  full.px = render::read_png(dir + "/full.png", full.w, full.h);
  ASSERT_EQ(full.w, 960);
  expect_scene_pixels(full, app);
  app.frame();
  EXPECT_FLOAT_EQ(app.render_scale(), 0.5f);
  // switching to auto and back keeps working
  app.set_render_scale_auto(true);
  for (int i = 0; i < 3; ++i) app.frame();
  EXPECT_TRUE(app.render_scale_auto());
  app.set_render_scale(0.75f);
  app.frame();
  EXPECT_FLOAT_EQ(app.render_scale(), 0.75f);
}

TEST(ViewApp, AnUnchangedSceneIsNotDrawnAgain) {
  ViewAppOptions o = tiny_options(640, 400);
  o.render_scale = 0.75f;
  ViewApp app(o);
  app.set_speed(0.01);
  ASSERT_TRUE(frames_until(app, [&] { return in_phase(app, EnginePhase::Spread); }));
  app.pause();
  for (int i = 0; i < 5; ++i) app.frame();  // a chunk in flight may still land
  int w, h;
  const std::vector<uint8_t> before = app.capture(w, h);
  const int64_t draws = app.scene_draws();
  for (int i = 0; i < 10; ++i) app.frame();
  EXPECT_EQ(app.scene_draws(), draws) << "paused and untouched, yet drawn again";
  EXPECT_EQ(app.capture(w, h), before) << "the window shows the same image";
  // anything the image depends on draws it again: the camera, an option, the scale, a step
  app.camera().orbit(0.2f, 0.f);
  app.frame();
  EXPECT_EQ(app.scene_draws(), draws + 1);
  app.set_light_background(true);
  app.frame();
  EXPECT_EQ(app.scene_draws(), draws + 2);
  app.set_render_scale(0.5f);
  app.frame();
  EXPECT_EQ(app.scene_draws(), draws + 3);
  const int64_t step = app.engine_frame()->step;
  app.single_step(3);
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_frame()->step >= step + 3; }, 30));
  app.frame();
  EXPECT_GE(app.scene_draws(), draws + 4);
}

TEST(ViewApp, ColourModesCutAwayAndCameraControlsDraw) {
  ViewApp app(tiny_options(640, 400));
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_ready(); }));
  for (render::ColourMode m : {render::ColourMode::Speed, render::ColourMode::UxOverU, render::ColourMode::ClumpId,
                               render::ColourMode::InJam, render::ColourMode::SizeClass}) {
    app.set_colour_mode(m);
    app.frame();
    EXPECT_EQ(app.last_view().colour_mode, m);
  }
  const size_t all = app.last_view().spheres.size();
  app.set_cut_y_over_D(5.0);  // half the width
  for (auto p : {render::CameraPreset::Top, render::CameraPreset::GapCloseUp, render::CameraPreset::Oblique}) {
    app.set_camera_preset(p);
    app.frame();
  }
  EXPECT_TRUE(std::isfinite(app.render_options().cut_y));
  EXPECT_GT(app.render_stats().spheres, 0u);
  EXPECT_LE(app.render_stats().spheres, all);
  app.camera().orbit(0.3f, 0.1f);
  app.camera().zoom(1.5f);
  app.set_follow_blade(true);
  const float off = app.camera().target[0] - app.last_view().blade_front_x;
  for (int i = 0; i < 5; ++i) app.frame();
  EXPECT_NEAR(app.camera().target[0] - app.last_view().blade_front_x, off, 1e-9f);
}

TEST(ViewApp, RecordingWritesOnePngPerFrame) {
  ViewApp app(tiny_options(320, 200));
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_ready(); }));
  const std::string dir = tmp_dir("rec");
  app.start_recording(dir);
  for (int i = 0; i < 6; ++i) app.frame();
  app.stop_recording();
  EXPECT_GE(app.recorded_frames(), 5u);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".png";
  EXPECT_EQ(files, app.recorded_frames());
  EXPECT_TRUE(fs::exists(dir + "/frame_000000.png"));
}

TEST(ViewApp, ReplaysTheSnapshotsOfARunDirectory) {
  const std::string run = tmp_dir("run");
  {
    scene::Scene sc = tiny_scene();
    sc.set("output.snapshot_interval_over_t0=0.02");
    record::SpreadingSession s(sc, run);
    s.start();
    for (int i = 0; i < 3000 && record::list_snapshots(run).size() < 4; ++i) s.step();
  }
  ASSERT_GE(record::list_snapshots(run).size(), 3u);
  ViewAppOptions o;
  o.source = run;
  o.width = 480;
  o.height = 300;
  ViewApp app(o);
  EXPECT_TRUE(app.replaying());
  EXPECT_EQ(app.engine_frame(), nullptr);
  app.frame();
  EXPECT_GT(app.last_view().spheres.size(), 60u);
  const float x0 = app.last_view().blade_front_x;
  app.set_replay_index(app.replay_count() - 1);
  app.frame();
  EXPECT_EQ(app.replay_index(), app.replay_count() - 1);
  EXPECT_GE(app.last_view().blade_front_x, x0);
  // bad input: an error, the replay stays
  EXPECT_FALSE(app.load(run + "/no-such-dir"));
  EXPECT_FALSE(app.last_error().empty());
  EXPECT_TRUE(app.replaying());
  // and back to a live scene
  EXPECT_TRUE(app.load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml")) << app.last_error();
  EXPECT_FALSE(app.replaying());
  ASSERT_NE(app.engine_frame(), nullptr);
}

TEST(ViewApp, HundredsOfFramesWithoutCrashOrGrowth) {
  ViewApp app(tiny_options(640, 400));
  app.set_speed(0.01);
  ASSERT_TRUE(frames_until(app, [&] { return app.engine_ready(); }));
  for (int i = 0; i < 60; ++i) app.frame();  // warm: buffers grown, plots full
  const long rss0 = rss_kb();
  for (int i = 0; i < 300; ++i) {
    app.frame();
    if (i == 100) app.set_gap_over_D(2.5);
    if (i == 200) app.set_colour_mode(render::ColourMode::Speed);
  }
  const long grow = rss_kb() - rss0;
  EXPECT_LT(grow, 40 * 1024) << "RSS grew by " << grow << " kB over 300 frames";
  EXPECT_GE(app.frames(), 360);
}
