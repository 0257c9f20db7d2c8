// Headless render tests: draw synthetic SceneViews through EGL (DISPLAY unset) and look at the
// pixels. If no EGL context can be made the tests FAIL (with the reason), never skip.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/colour_map.h"
#include "render/ffmpeg_pipe.h"
#include "render/headless.h"
#include "render/image_io.h"
#include "render/shaders.h"
#include "render/synthetic_scene.h"
#include "../pixels.h"

using namespace spreadlab::render;
using spreadlab::test::Image;
using spreadlab::test::near;
using spreadlab::test::shade_of;
using spreadlab::test::to8;
namespace fs = std::filesystem;

namespace {

constexpr int W = 320, H = 180;

std::string tmp_dir() {
  const fs::path d = fs::temp_directory_path() / ("spreadlab_test_render_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d.string();
}

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    unsetenv("DISPLAY");
    try {
      renderer_ = std::make_unique<HeadlessRenderer>(W, H, "egl");
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    renderer_.reset();
    std::error_code ec;
    fs::remove_all(tmp_dir(), ec);
  }
  void SetUp() override {
    ASSERT_TRUE(renderer_) << "headless EGL rendering is not available, so the render tests fail:\n" << error_;
    renderer_->resize(W, H);
  }
  static HeadlessRenderer& r() { return *renderer_; }
  static Image draw(const SceneView& v, const Camera& c, const RenderOptions& o = {}) {
    r().draw(v, c, o);
    Image img;
    img.w = r().width();
    img.h = r().height();
    r().read_rgba(img.px);
    return img;
  }
  static SceneView scene() {
    SyntheticSceneOptions so;
    so.spheres = 400;
    return make_synthetic_scene(so);
  }
  static std::unique_ptr<HeadlessRenderer> renderer_;
  static std::string error_;
};
std::unique_ptr<HeadlessRenderer> Render::renderer_;
std::string Render::error_;

}  // namespace

TEST(Shaders, AreEmbedded) {
  for (const char* n : {"sphere.vert.glsl", "sphere.frag.glsl", "line.vert.glsl", "flat.frag.glsl",
                        "mesh.vert.glsl", "mesh.frag.glsl", "overlay.vert.glsl"})
    EXPECT_NE(std::string(shader_source(n)).find("#version"), std::string::npos) << n;
  EXPECT_THROW(shader_source("nope.glsl"), std::runtime_error);
}

TEST(ColourMap, ModesAndNames) {
  for (ColourMode m : {ColourMode::SizeClass, ColourMode::Speed, ColourMode::UxOverU, ColourMode::ClumpId, ColourMode::InJam})
    EXPECT_EQ(colour_mode_from_name(colour_mode_name(m)), m);
  EXPECT_THROW(colour_mode_from_name("rainbow"), std::invalid_argument);
  const ColourLut cls = make_lut(ColourMode::SizeClass);
  EXPECT_NE(to8(sphere_colour(cls, 0, 0, 0, 2)), to8(sphere_colour(cls, 1, 0, 0, 2)));
  const ColourLut speed = make_lut(ColourMode::Speed);
  const Rgb lo = sphere_colour(speed, 0.f, 0, 0.f, 1.f), hi = sphere_colour(speed, 1.f, 0, 0.f, 1.f);
  EXPECT_LT(lo[0] + lo[1] + lo[2], hi[0] + hi[1] + hi[2]);  // sequential: dark to bright
  const Rgb clamped = sphere_colour(speed, 5.f, 0, 0.f, 1.f);
  EXPECT_EQ(to8(clamped), to8(hi));
  const ColourLut jam = make_lut(ColourMode::InJam);
  EXPECT_NE(to8(sphere_colour(jam, 1.f, 0, 0, 1)), to8(sphere_colour(jam, 0.f, 0, 0, 1)));
}

TEST(Camera, PresetsFrameTheScene) {
  const SceneView v = make_synthetic_scene({});
  for (CameraPreset p : {CameraPreset::GapCloseUp, CameraPreset::Side, CameraPreset::Top, CameraPreset::FollowBlade,
                         CameraPreset::Oblique}) {
    const Camera c = camera_preset(p, v, float(W) / float(H));
    EXPECT_EQ(camera_preset_from_name(camera_preset_name(p)), p);
    float x, y;
    // The blade's lower front edge is in view in every preset.
    ASSERT_TRUE(c.project({v.blade_front_x, 0.5f * v.domain_hi[1], v.blade_edge_z}, W, H, x, y)) << camera_preset_name(p);
    EXPECT_GT(x, 0.f) << camera_preset_name(p);
    EXPECT_LT(x, float(W)) << camera_preset_name(p);
    EXPECT_GT(y, 0.f) << camera_preset_name(p);
    EXPECT_LT(y, float(H)) << camera_preset_name(p);
  }
  Camera c = camera_preset(CameraPreset::Side, v, 1.5f);
  const float d = c.distance;
  c.zoom(2.f);
  EXPECT_FLOAT_EQ(c.distance, 0.5f * d);
  c.orbit(0.f, 10.f);
  EXPECT_LE(c.pitch, 1.5708f);
}

TEST_F(Render, ContextIsHeadlessOpenGL33Core) {
  EXPECT_GE(r().context().gl_version_number(), 33) << r().context().gl_version();
  EXPECT_EQ(r().context().backend().rfind("egl", 0), 0u);
  std::printf("renderer: %s, %s, %s\n", r().context().gl_renderer().c_str(), r().context().gl_version().c_str(),
              r().context().backend().c_str());
}

TEST_F(Render, BladeHeapBackgroundAndBase) {
  const SceneView v = scene();
  const Camera cam = camera_preset(CameraPreset::Side, v, r().aspect());
  RenderOptions opt;
  opt.show_chains = false;
  const Image img = draw(v, cam, opt);
  float x, y;
  // Blade: the middle of its front face (nearest y face), well above the heap.
  const Box& blade = v.boxes[0];
  ASSERT_TRUE(cam.project({0.5f * (blade.lo[0] + blade.hi[0]), blade.lo[1], 0.5f * (blade.lo[2] + blade.hi[2]) + 0.3f * (blade.hi[2] - blade.lo[2])}, W, H, x, y));
  EXPECT_TRUE(shade_of(img.at(int(x), int(y)), kSyntheticBladeColour, 0.08f))
      << "blade pixel " << img.at(int(x), int(y))[0] << "," << img.at(int(x), int(y))[1] << "," << img.at(int(x), int(y))[2];
  // Heap: just in front of the blade, low down: a sphere colour of one of the three classes.
  ASSERT_TRUE(cam.project({v.blade_front_x + 2.f * 45e-6f, 0.f, 1.2f * 45e-6f}, W, H, x, y));
  const ColourLut lut = make_lut(ColourMode::SizeClass);
  int heap_hits = 0, heap_total = 0;
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      const auto p = img.at(int(x) + dx, int(y) + dy);
      ++heap_total;
      for (int k = 0; k < 3; ++k)
        if (shade_of(p, lut.colours[size_t(k)], 0.1f)) {
          ++heap_hits;
          break;
        }
    }
  if (heap_hits <= heap_total * 2 / 3)
    for (int dy = -3; dy <= 3; dy += 3) {
      const auto p = img.at(int(x), int(y) + dy);
      std::printf("pixel %d,%d: %d %d %d\n", int(x), int(y) + dy, p[0], p[1], p[2]);
    }
  if (heap_hits <= heap_total * 2 / 3) write_png(tmp_dir() + "/side.png", img.w, img.h, img.px.data());
  EXPECT_GT(heap_hits, heap_total * 2 / 3) << "at " << x << "," << y << ": heap pixels that are particle colours: " << heap_hits << "/" << heap_total;
  // Background: below the domain (bottom rows), exactly the clear colour.
  const auto bg = to8(opt.background());
  for (int xx : {5, W / 2, W - 5}) EXPECT_TRUE(near(img.at(xx, H - 3), bg, 1)) << "x " << xx;
  // The base row (grey cylinders) just below z = 0, behind the layer, under the far end.
  ASSERT_TRUE(cam.project({v.domain_hi[0] - 2e-6f, 0.f, -0.5f * 45e-6f}, W, H, x, y));
  EXPECT_FALSE(near(img.at(int(x), int(y)), bg, 4)) << "base cylinders missing";
}

TEST_F(Render, LightBackgroundOption) {
  const SceneView v = scene();
  RenderOptions opt;
  opt.light_background = true;
  const Image img = draw(v, camera_preset(CameraPreset::Side, v, r().aspect()), opt);
  EXPECT_TRUE(near(img.at(W / 2, H - 3), to8(opt.background_light), 1));
}

TEST_F(Render, ForceChainsPresentWhenOnAbsentWhenOff) {
  SceneView v = scene();
  ASSERT_FALSE(v.chains.empty());
  const Camera cam = camera_preset(CameraPreset::Side, v, r().aspect());
  RenderOptions off, on;
  off.show_chains = false;
  off.show_overlay = on.show_overlay = false;  // the overlay names the chain count
  const Image a = draw(v, cam, off), b = draw(v, cam, on), a2 = draw(v, cam, off);
  EXPECT_EQ(a.px, a2.px) << "rendering is not deterministic";
  // Chain pixels: those that change, and are in the force colour range (yellow .. dark red).
  int changed = 0, chain_coloured = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const auto p = a.at(x, y), q = b.at(x, y);
      if (p == q) continue;
      ++changed;
      if (q[0] > q[2] + 40 && q[0] >= q[1]) ++chain_coloured;
    }
  EXPECT_GT(changed, 100) << "no force-chain layer";
  EXPECT_GT(chain_coloured, changed / 2);
  // Threshold: the strongest 10 % draw fewer chain pixels.
  on.chain_fraction = 0.1f;
  const Image c = draw(v, cam, on);
  EXPECT_LT(r().renderer().last_stats().chains_drawn, v.chains.size() / 5);
  int changed10 = 0;
  for (size_t i = 0; i < a.px.size(); i += 4)
    if (a.px[i] != c.px[i] || a.px[i + 1] != c.px[i + 1] || a.px[i + 2] != c.px[i + 2]) ++changed10;
  EXPECT_LT(changed10, changed);
  EXPECT_GT(changed10, 0);
  // No chains in the view: nothing changes.
  v.chains.clear();
  EXPECT_EQ(draw(v, cam, on).px, a.px);
}

namespace {
SceneView two_spheres(bool near_first) {
  SceneView v;
  v.colour_mode = ColourMode::SizeClass;
  const SphereInstance near_s{{0.f, -0.5f, 0.f}, 0.3f, 0.f, 0};  // class 0, closer to a camera at -y
  const SphereInstance far_s{{0.1f, 0.5f, 0.05f}, 0.6f, 1.f, 1};  // class 1, bigger, behind
  if (near_first) v.spheres = {near_s, far_s};
  else v.spheres = {far_s, near_s};
  v.domain_lo = {-1, -1, -1};
  v.domain_hi = {1, 1, 1};
  return v;
}
Camera front_camera(bool ortho) {
  Camera c;
  c.target = {0, 0, 0};
  c.distance = 5.f;
  c.orthographic = ortho;
  c.ortho_height = 2.f;
  c.fov_y = 2.f * std::atan(1.f / 5.f);
  return c;
}
}  // namespace

TEST_F(Render, NearSphereOccludesFarOneInAnyOrder) {
  const ColourLut lut = make_lut(ColourMode::SizeClass);
  RenderOptions opt;
  opt.show_legend = false;
  for (bool ortho : {false, true})
    for (bool near_first : {true, false})
      for (bool quads : {false, true}) {
        opt.force_quads = quads;
        const Camera cam = front_camera(ortho);
        const Image img = draw(two_spheres(near_first), cam, opt);
        float x, y;
        ASSERT_TRUE(cam.project({0.f, -0.5f, 0.f}, W, H, x, y));
        const std::string what = std::string(ortho ? "ortho" : "perspective") + (near_first ? ", near first" : ", far first") +
                                 (quads ? ", quads" : ", points");
        EXPECT_TRUE(shade_of(img.at(int(x), int(y)), lut.colours[0], 0.12f)) << what;
        // Beside the near sphere, the far one shows.
        ASSERT_TRUE(cam.project({0.1f + 0.45f, 0.5f, 0.05f}, W, H, x, y));
        EXPECT_TRUE(shade_of(img.at(int(x), int(y)), lut.colours[1], 0.12f)) << what;
      }
}

TEST_F(Render, IntersectingSpheresShowTheirIntersection) {
  // Two equal spheres overlapping along x at the same depth: left of the midpoint the left one
  // wins, right of it the right one (correct per-pixel depth, not draw order).
  SceneView v;
  v.spheres = {{{-0.25f, 0.f, 0.f}, 0.4f, 0.f, 0}, {{0.25f, 0.f, 0.f}, 0.4f, 1.f, 1}};
  const ColourLut lut = make_lut(ColourMode::SizeClass);
  RenderOptions opt;
  opt.show_legend = false;
  for (bool flip : {false, true}) {
    if (flip) std::swap(v.spheres[0], v.spheres[1]);
    const Camera cam = front_camera(false);
    const Image img = draw(v, cam, opt);
    float x, y;
    ASSERT_TRUE(cam.project({-0.05f, 0.f, 0.f}, W, H, x, y));
    EXPECT_TRUE(shade_of(img.at(int(x), int(y)), lut.colours[0], 0.12f));
    ASSERT_TRUE(cam.project({0.05f, 0.f, 0.f}, W, H, x, y));
    EXPECT_TRUE(shade_of(img.at(int(x), int(y)), lut.colours[1], 0.12f));
  }
}

TEST_F(Render, PointsAndQuadsAgree) {
  const SceneView v = scene();
  const Camera cam = camera_preset(CameraPreset::GapCloseUp, v, r().aspect());
  RenderOptions a, b;
  b.force_quads = true;
  const Image p = draw(v, cam, a), q = draw(v, cam, b);
  double diff = 0;
  for (size_t i = 0; i < p.px.size(); ++i) diff += std::abs(int(p.px[i]) - int(q.px[i]));
  EXPECT_LT(diff / double(p.px.size()), 0.5) << "point sprites and quads draw different spheres";
}

TEST_F(Render, OverlayTextLegendAndJamMarker) {
  SceneView v = scene();
  const Camera cam = camera_preset(CameraPreset::Side, v, r().aspect());
  RenderOptions none;
  none.show_overlay = false;
  none.show_legend = false;
  const Image plain = draw(v, cam, none);
  v.jam_marker = true;
  const Image full = draw(v, cam, {});
  auto changed_in = [&](int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += plain.at(x, y) != full.at(x, y);
    return n;
  };
  EXPECT_GT(changed_in(0, 0, W / 3, H / 5), 50) << "overlay text (top-left)";
  EXPECT_GT(changed_in(W * 3 / 4, 0, W, H / 4), 50) << "legend (top-right)";
  // Jam marker: red box at the top centre.
  const auto p = full.at(W / 2 - 12, 6);
  EXPECT_GT(p[0], 150);
  EXPECT_LT(p[1], 80);
}

TEST_F(Render, ColourModesChangeTheHeap) {
  SceneView v = scene();
  const Camera cam = camera_preset(CameraPreset::GapCloseUp, v, r().aspect());
  std::vector<std::vector<uint8_t>> frames;
  for (ColourMode m : {ColourMode::SizeClass, ColourMode::Speed, ColourMode::UxOverU, ColourMode::ClumpId, ColourMode::InJam}) {
    v.colour_mode = m;
    for (size_t i = 0; i < v.spheres.size(); ++i) {
      v.spheres[i].value = m == ColourMode::SizeClass ? float(i % 3) : m == ColourMode::InJam ? float(i % 2) : float(i % 50) / 50.f;
    }
    v.value_min = m == ColourMode::SizeClass ? 0.f : 0.f;
    v.value_max = m == ColourMode::SizeClass ? 2.f : 1.f;
    frames.push_back(draw(v, cam, {}).px);
  }
  for (size_t i = 0; i < frames.size(); ++i)
    for (size_t j = i + 1; j < frames.size(); ++j) EXPECT_NE(frames[i], frames[j]) << i << " vs " << j;
}

TEST_F(Render, CutAwayHidesSpheres) {
  const SceneView v = scene();
  const Camera cam = camera_preset(CameraPreset::Side, v, r().aspect());
  RenderOptions all, cut;
  cut.cut_y = -1.f;  // hides every sphere
  cut.show_chains = all.show_chains = false;
  cut.show_legend = all.show_legend = false;
  const Image a = draw(v, cam, all), b = draw(v, cam, cut);
  all.show_spheres = false;
  const Image c = draw(v, cam, all);
  EXPECT_NE(a.px, b.px);
  EXPECT_EQ(b.px, c.px);
}

TEST_F(Render, MatchesReferenceImage) {
  // The synthetic scene, side view, 320x180, default options. llvmpipe is deterministic; allow
  // a mean absolute difference of 1.5 (of 255) per channel and 2 % of pixels off by > 48, for
  // other Mesa versions. Regenerate with SPREADLAB_UPDATE_REFERENCE=1.
  const SceneView v = scene();
  const Image img = draw(v, camera_preset(CameraPreset::GapCloseUp, v, r().aspect()), {});
  const std::string path = std::string(SPREADLAB_REFERENCE_DIR) + "/synthetic_gap_320x180.png";
  if (std::getenv("SPREADLAB_UPDATE_REFERENCE")) {
    write_png(path, img.w, img.h, img.px.data());
    std::printf("wrote %s\n", path.c_str());
  }
  int rw = 0, rh = 0;
  std::vector<uint8_t> ref;
  ASSERT_NO_THROW(ref = read_png(path, rw, rh)) << path;
  ASSERT_EQ(rw, img.w);
  ASSERT_EQ(rh, img.h);
  double sum = 0;
  size_t bad = 0;
  for (size_t i = 0; i < ref.size(); i += 4) {
    int worst = 0;
    for (size_t k = 0; k < 3; ++k) {
      const int d = std::abs(int(ref[i + k]) - int(img.px[i + k]));
      sum += d;
      worst = std::max(worst, d);
    }
    bad += worst > 48;
  }
  const double mean = sum / double(ref.size() / 4 * 3);
  if (mean > 1.5) write_png(tmp_dir() + "/actual_synthetic_gap_320x180.png", img.w, img.h, img.px.data());
  EXPECT_LT(mean, 1.5) << "mean abs diff vs " << path << " (actual written to " << tmp_dir() << ")";
  EXPECT_LT(double(bad), 0.02 * double(ref.size() / 4));
}

TEST_F(Render, PngRoundTrip) {
  const SceneView v = scene();
  r().draw(v, camera_preset(CameraPreset::Side, v, r().aspect()), {});
  std::vector<uint8_t> px;
  r().read_rgba(px);
  const std::string path = tmp_dir() + "/frame.png";
  r().save_png(path);
  int w = 0, h = 0;
  const auto back = read_png(path, w, h);
  EXPECT_EQ(w, W);
  EXPECT_EQ(h, H);
  EXPECT_EQ(back, px);
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", w, h, px.data()), std::runtime_error);
}

TEST_F(Render, FfmpegPipeWritesAPlayableH264Movie) {
  SceneView v = scene();
  const std::string dir = tmp_dir(), path = dir + "/movie.mp4";
  const int frames = 12;
  {
    FfmpegPipe pipe(path, r().width(), r().height(), 24.0);
    std::vector<uint8_t> px;
    Camera cam = camera_preset(CameraPreset::FollowBlade, v, r().aspect());
    for (int f = 0; f < frames; ++f) {
      for (auto& b : v.boxes)
        if (!b.wireframe) b.lo[0] += 2e-6f, b.hi[0] += 2e-6f;
      v.blade_front_x += 2e-6f;
      cam.follow_blade(v);
      r().draw(v, cam, {});
      r().read_rgba_gl(px);
      pipe.write_frame(px.data());
    }
    EXPECT_FALSE(fs::exists(path)) << "the movie appears only when complete";
    pipe.close();
    EXPECT_EQ(pipe.frames_written(), frames);
  }
  ASSERT_TRUE(fs::exists(path));
  const std::string cmd = "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                          "stream=codec_name,nb_read_frames,width,height -of csv=p=0 '" + path + "'";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = {0};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  ASSERT_EQ(::pclose(p), 0) << "ffprobe failed";
  const std::string out(buf, n);
  EXPECT_EQ(out.substr(0, out.find_last_not_of("\r\n") + 1), "h264," + std::to_string(W) + "," + std::to_string(H) + "," + std::to_string(frames)) << out;
}

TEST_F(Render, FfmpegPipeReportsFailure) {
  // ffmpeg cannot write into a missing directory: close() (or a write) throws with its message.
  auto run = [] {
    FfmpegPipe pipe("/nonexistent-dir/movie.mp4", 64, 32, 10.0);
    std::vector<uint8_t> px(64 * 32 * 4, 128);
    for (int i = 0; i < 50; ++i) pipe.write_frame(px.data());
    pipe.close();
  };
  EXPECT_THROW(run(), std::runtime_error);
  FfmpegOptions bad;
  bad.ffmpeg = "/nonexistent/ffmpeg";
  EXPECT_THROW(FfmpegPipe("x.mp4", 64, 32, 10.0, bad), std::runtime_error);
}

TEST_F(Render, ResizeAndMultisample) {
  const SceneView v = scene();
  r().resize(160, 90);
  r().draw(v, camera_preset(CameraPreset::Side, v, r().aspect()), {});
  std::vector<uint8_t> px;
  r().read_rgba(px);
  EXPECT_EQ(px.size(), size_t(160 * 90 * 4));
  HeadlessRenderer ms(160, 90, "egl", 4);
  ms.draw(v, camera_preset(CameraPreset::Side, v, ms.aspect()), {});
  std::vector<uint8_t> px4;
  ms.read_rgba(px4);
  EXPECT_EQ(px4.size(), px.size());
  EXPECT_NE(px4, px);  // anti-aliased edges
}

TEST(Backend, UnknownNameIsAnError) {
  EXPECT_THROW(initialize_backend("vulkan"), std::runtime_error);
  EXPECT_THROW(HeadlessRenderer(64, 64, "glfw"), std::invalid_argument);
}
