// test_render_engine: the engine's state as a SceneView, drawn headless (EGL, DISPLAY unset).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/analysis/flow_csv.h"
#include "engine/analysis/jams.h"
#include "engine/analysis/patches.h"
#include "engine/record/session.h"
#include "engine/scene/scene.h"
#include "render/camera.h"
#include "render/colour_map.h"
#include "render/engine_view/jam_clips.h"
#include "render/engine_view/patch_images.h"
#include "render/engine_view/render_driver.h"
#include "render/engine_view/snapshot_view.h"
#include "render/engine_view/synthetic_snapshot.h"
#include "render/headless.h"
#include "render/image_io.h"
#include "../pixels.h"

using namespace spreadlab;
using namespace spreadlab::render;
using spreadlab::test::Image;
using spreadlab::test::near;
using spreadlab::test::shade_of;
using spreadlab::test::to8;
namespace fs = std::filesystem;

namespace {

constexpr int W = 320, H = 180;

std::string tmp_dir(const std::string& what) {
  const fs::path d = fs::temp_directory_path() / ("spreadlab_test_render_engine_" + what + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// ffprobe's codec, width, height and decoded frame count of a movie ("" if it fails).
std::string probe(const std::string& path) {
  const std::string cmd = "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                          "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + path + "'";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "";
  char buf[256] = {0};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  if (::pclose(p) != 0) return "";
  std::string out(buf, n);
  return out.substr(0, out.find_last_not_of("\r\n") + 1);
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

HeadlessRenderer& renderer() {
  static std::unique_ptr<HeadlessRenderer> r;
  if (!r) {
    unsetenv("DISPLAY");
    r = std::make_unique<HeadlessRenderer>(W, H, "egl");
  }
  return *r;
}

Image draw(const SceneView& v, const Camera& cam, const RenderOptions& opt = {}) {
  renderer().draw(v, cam, opt);
  Image img;
  img.w = W;
  img.h = H;
  renderer().read_rgba(img.px);
  return img;
}

// The CI scene made tiny (seconds): 60 clumps, a 4 D layer, the bed cached in a temp folder
// shared by the test processes.
scene::Scene tiny_scene() {
  scene::Scene sc = scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml");
  sc.set("powder.clumps=60");
  sc.set("bed.heap_length_over_D=6");
  sc.set("domain.length_over_D=24");
  sc.set("run.threads=2");
  sc.set("bed.settle_max_time=0.01");  // a loosely settled bed is enough to draw
  sc.set("bed.settle_relax_time=1e-4");
  sc.set("bed.settle_ke_per_clump=1e-14");
  sc.set("blade.lift_speed=1.0");  // m/s: lifted to the gap in 0.1 t0
  sc.set("blade.thickness_over_D=2");
  sc.set("run.layer_length_over_D=3");
  sc.set("run.analysis_length_over_D=3");
  sc.set("bed.cache_dir=" + (fs::temp_directory_path() / "spreadlab_test_render_engine_beds").string());
  return sc;
}

// Four clumps of two spheres in a row along x, width 10 D: clumps 0-1 and 1-2 touch (two and
// one sphere pairs), clump 3 sits across the periodic y boundary from clump 0 and touches it.
record::Snapshot tiny_snapshot() {
  record::Snapshot s;
  s.D = 1e-4;
  s.U = 0.1;
  s.t0 = s.D / s.U;
  s.time = 2.5 * s.t0;
  s.gap = 2 * s.D;
  s.width = 10 * s.D;
  s.length = 20 * s.D;
  s.cylinder_d = s.D;
  s.blade_x_front = 10 * s.D;
  s.blade_z_edge = 2 * s.D;
  s.blade_speed = s.U;
  s.blade_thickness = 4 * s.D;
  s.blade_height = 10 * s.D;
  const double D = s.D;
  const double cx[4] = {12 * D, 13 * D, 14 * D, 12 * D};
  const double cy[4] = {0.3 * D, 0.3 * D, 0.3 * D, 9.6 * D};
  for (int c = 0; c < 4; ++c) {
    record::Snapshot::Clump k{};
    k.pos[0] = cx[c];
    k.pos[1] = cy[c];
    k.pos[2] = 0.5 * D;
    k.quat[0] = 1;
    k.vel[0] = 0.05 * c;
    k.size_class = c % 2;
    k.d_v = float(D);
    k.first_sphere = uint32_t(2 * c);
    k.n_spheres = 2;
    s.clumps.push_back(k);
    for (int j = 0; j < 2; ++j)
      s.spheres.push_back({{float(cx[c]), float(cy[c] + (j - 0.5) * 0.2 * D), float(0.5 * D)}, float(0.5 * D),
                           uint32_t(c)});
  }
  s.contacts = {{0, 2, 1e-6f}, {1, 3, 2e-6f}, {2, 4, 4e-6f}, {0, 1, 9e-6f} /* same clump: ignored */,
                {0, 6, 5e-6f} /* across the y boundary: skipped */};
  return s;
}

}  // namespace

TEST(SnapshotView, CountsSpheresChainsBoxesAndBase) {
  const record::Snapshot s = tiny_snapshot();
  const SceneView v = scene_view_from_snapshot(s);
  EXPECT_EQ(v.spheres.size(), 8u);
  ASSERT_EQ(v.chains.size(), 2u);  // clumps 0-1 (two pairs summed) and 1-2
  EXPECT_FLOAT_EQ(v.chains[0].force, 3e-6f);
  EXPECT_FLOAT_EQ(v.chains[1].force, 4e-6f);
  EXPECT_FLOAT_EQ(v.chains[0].a[0], float(12 * s.D));
  EXPECT_FLOAT_EQ(v.chains[0].b[0], float(13 * s.D));
  ASSERT_EQ(v.boxes.size(), 2u);  // blade + domain outline
  EXPECT_FALSE(v.boxes[0].wireframe);
  EXPECT_TRUE(v.boxes[1].wireframe);
  EXPECT_FLOAT_EQ(v.boxes[0].hi[0], float(s.blade_x_front));
  EXPECT_FLOAT_EQ(v.boxes[0].lo[2], float(s.blade_z_edge));
  ASSERT_EQ(v.bases.size(), 1u);
  EXPECT_FLOAT_EQ(v.bases[0].z_axis, float(-0.5 * s.D));
  EXPECT_FLOAT_EQ(v.blade_front_x, float(s.blade_x_front));
  ASSERT_GE(v.overlay.size(), 2u);
  EXPECT_NE(v.overlay[0].find("t/t0 = 2.50"), std::string::npos);
  EXPECT_NE(v.overlay[1].find("gap = 2.00 D"), std::string::npos);
  // Chains only between touching clumps.
  std::set<std::pair<float, float>> ends;
  for (const auto& c : v.chains) ends.insert({c.a[0], c.b[0]});
  EXPECT_EQ(ends.size(), 2u);
}

TEST(SnapshotView, ColourModesAndJamMarker) {
  const record::Snapshot s = tiny_snapshot();
  ViewOptions o;
  o.colour = ColourMode::UxOverU;
  SceneView v = scene_view_from_snapshot(s, o);
  EXPECT_FLOAT_EQ(v.spheres[6].value, 1.5f);  // clump 3: u_x = 0.15, U = 0.1
  o.colour = ColourMode::Speed;
  v = scene_view_from_snapshot(s, o);
  EXPECT_NEAR(v.spheres[2].value, 0.05f, 1e-7);
  o.colour = ColourMode::SizeClass;
  v = scene_view_from_snapshot(s, o);
  EXPECT_EQ(v.spheres[2].value, 1.f);
  o.colour = ColourMode::InJam;
  o.clump_in_jam = {0, 1, 0, 0};
  o.jam_active = true;
  o.jam_duration_s = 0.3 * s.t0;
  o.chains = false;
  v = scene_view_from_snapshot(s, o);
  EXPECT_EQ(v.spheres[0].value, 0.f);
  EXPECT_EQ(v.spheres[2].value, 1.f);
  EXPECT_TRUE(v.chains.empty());
  EXPECT_TRUE(v.jam_marker);
  ASSERT_GE(v.overlay.size(), 3u);
  EXPECT_NE(v.overlay[2].find("JAM"), std::string::npos);
  EXPECT_NE(v.overlay[2].find("0.30"), std::string::npos);
}

// ---- A real tiny run, drawn -------------------------------------------------------------

TEST(TinyRun, FrameShowsBladeParticlesBackgroundAndChains) {
  record::SpreadingSession session(tiny_scene(), "");
  session.start();
  for (int i = 0; i < 200 && !session.done(); ++i) session.step();
  const record::Snapshot s = session.snapshot();
  ASSERT_GT(s.spheres.size(), 60u);
  ASSERT_FALSE(s.contacts.empty()) << "a settled bed has touching clumps";
  ViewOptions vo;
  vo.chains = false;
  const SceneView v = scene_view_from_session(session, vo);
  EXPECT_EQ(v.spheres.size(), s.spheres.size());
  EXPECT_TRUE(v.chains.empty());
  const Camera cam = camera_preset(CameraPreset::Side, v, renderer().aspect());
  RenderOptions ro;
  ro.show_chains = false;
  const Image img = draw(v, cam, ro);
  float x = 0, y = 0;
  // Blade: its near face, well above the heap.
  const Box& blade = v.boxes[0];
  ASSERT_TRUE(cam.project({0.5f * (blade.lo[0] + blade.hi[0]), 0.f, blade.lo[2] + 0.7f * (blade.hi[2] - blade.lo[2])}, W,
                          H, x, y));
  EXPECT_TRUE(shade_of(img.at(int(x), int(y)), kBladeColour, 0.08f))
      << "blade pixel " << img.at(int(x), int(y))[0] << "," << img.at(int(x), int(y))[1] << "," << img.at(int(x), int(y))[2];
  // Particles: the sphere nearest the camera (smallest y) shows its class colour at its centre.
  size_t nearest = 0;
  for (size_t i = 0; i < v.spheres.size(); ++i)
    if (v.spheres[i].centre[1] - v.spheres[i].radius < v.spheres[nearest].centre[1] - v.spheres[nearest].radius) nearest = i;
  const SphereInstance& sp = v.spheres[nearest];
  ASSERT_TRUE(cam.project(sp.centre, W, H, x, y));
  const Rgb want = sphere_colour(make_lut(ColourMode::SizeClass), sp.value, sp.clump, v.value_min, v.value_max);
  EXPECT_TRUE(shade_of(img.at(int(x), int(y)), want, 0.1f))
      << "sphere pixel " << img.at(int(x), int(y))[0] << "," << img.at(int(x), int(y))[1] << "," << img.at(int(x), int(y))[2];
  // Background beside the domain.
  const auto bg = to8(ro.background());
  EXPECT_TRUE(near(img.at(2, H / 2), bg, 1));
  EXPECT_TRUE(near(img.at(W - 3, H / 2), bg, 1));
  // Force chains on: pixels change where the chains are drawn.
  vo.chains = true;
  const SceneView vc = scene_view_from_session(session, vo);
  ASSERT_FALSE(vc.chains.empty());
  ro.show_chains = true;
  const Image imc = draw(vc, cam, ro);
  EXPECT_GT(renderer().renderer().last_stats().chains_drawn, 0u);
  int changed = 0;
  for (size_t i = 0; i < img.px.size(); i += 4)
    changed += img.px[i] != imc.px[i] || img.px[i + 1] != imc.px[i + 1] || img.px[i + 2] != imc.px[i + 2];
  EXPECT_GT(changed, 20) << "force chains are not visible";
}

TEST(TinyRun, RenderSceneWritesFramesMovieRunAndPatchMapsThenReplays) {
  const std::string dir = tmp_dir("scene");
  RenderJob job;
  job.out = dir;
  job.width = W;
  job.height = H;
  job.frames = true;
  job.movie = true;
  job.write_run = true;
  job.progress = false;
  job.frame_interval_over_t0 = 1.0;
  job.view.chains = true;
  job.camera = CameraPreset::FollowBlade;
  job.jams = true;
  const RenderResult r = render_scene(tiny_scene(), job);
  // --jams: the sparse flow of 60 clumps jams; every clip is in the index and plays.
  const nlohmann::json idx = read_json(r.jam_index);
  EXPECT_EQ(idx["clips"].size(), r.clips.size());
  EXPECT_GE(r.clips.size(), 1u) << "the tiny scene jams";
  for (const auto& c : r.clips) EXPECT_TRUE(fs::exists(dir + "/jams/" + c.file)) << c.file;
  if (!r.clips.empty()) {
    EXPECT_EQ(probe(dir + "/jams/" + r.clips[0].file),
              "h264," + std::to_string(W) + "," + std::to_string(H) + "," + std::to_string(r.clips[0].frames));
  }
  ASSERT_GE(r.frames, 5);
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir + "/frames")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, r.frames);
  EXPECT_TRUE(fs::exists(dir + "/frames/frame_000000.png"));
  EXPECT_EQ(probe(r.movie), "h264," + std::to_string(W) + "," + std::to_string(H) + "," + std::to_string(r.frames));
  EXPECT_TRUE(fs::exists(dir + "/run/summary.json"));
  ASSERT_FALSE(r.patch_overlay.empty());
  int w = 0, h = 0;
  const std::vector<uint8_t> ov = read_png(r.patch_overlay, w, h);
  EXPECT_EQ(w, W);
  EXPECT_EQ(h, H);
  EXPECT_TRUE(fs::exists(r.patch_map));

  // Replay of the run directory: one frame per snapshot (interval 0), patch maps again.
  RenderJob rj = job;
  rj.out = dir + "/replay";
  rj.movie = false;
  rj.write_run = false;
  rj.frame_interval_over_t0 = 0.0;
  const RenderResult rr = render_run_dir(dir + "/run", rj);
  EXPECT_EQ(size_t(rr.frames), record::list_snapshots(dir + "/run").size());
  EXPECT_TRUE(fs::exists(rj.out + "/patch_overlay.png"));
  fs::remove_all(dir);
}

// ---- Jam clips -------------------------------------------------------------------------

TEST(JamClips, SyntheticFlowWithAKnownZeroRunGivesOneClipAndAnIndexEntry) {
  const std::string dir = tmp_dir("jams");
  record::Snapshot snap = tiny_snapshot();
  const double t0 = snap.t0, fw = 0.005 * t0;
  // 200 file windows (1 t0): zero for the first 4 (censored: the start), for [60, 90) (0.15 t0:
  // the jam) and for [120, 124) (0.02 t0: too short for a clip).
  std::vector<double> all(200, 1e-12);
  for (int i : {0, 1, 2, 3}) all[size_t(i)] = 0;
  for (int i = 60; i < 90; ++i) all[size_t(i)] = 0;
  for (int i = 120; i < 124; ++i) all[size_t(i)] = 0;
  JamClipOptions o;
  o.dir = dir;
  o.t0 = t0;
  o.width = W;
  o.height = H;
  std::vector<std::pair<double, ViewOptions>> seen;
  JamClipper clipper(o, [&](const record::Snapshot& s, const ViewOptions& vo, std::vector<uint8_t>& rgba) {
    seen.emplace_back(s.time, vo);
    const SceneView v = scene_view_from_snapshot(s, vo);
    renderer().draw(v, camera_preset(CameraPreset::GapCloseUp, v, renderer().aspect()), {});
    renderer().read_rgba_gl(rgba);
  });
  for (int k = 0; k <= 100; ++k) {
    snap.time = k * 0.01 * t0;
    const size_t have = std::min<size_t>(all.size(), size_t(snap.time / fw + 1e-9) + 1);
    clipper.update_flow(0.0, fw, std::vector<double>(all.begin(), all.begin() + long(have)));
    clipper.add_frame(snap);
  }
  clipper.finish(snap.time);
  ASSERT_EQ(clipper.clips().size(), 1u);
  const ClipInfo& c = clipper.clips()[0];
  EXPECT_NEAR(c.t_start, 60 * fw, 1e-12);
  EXPECT_NEAR(c.duration_over_t0(t0), 0.15, 1e-9);
  EXPECT_FALSE(c.censored);
  EXPECT_NEAR(c.clip_from, 0.20 * t0, 1e-9);  // 0.1 t0 before, from the ring buffer
  EXPECT_NEAR(c.clip_to, 0.60 * t0, 1e-9);    // 0.15 t0 after
  EXPECT_EQ(c.frames, 41);
  // The same jams as analysis A6 on the whole series.
  analysis::FlowSeries fs_;
  for (size_t i = 0; i < all.size(); ++i) {
    fs_.t_start.push_back(double(i) * fw);
    fs_.t_end.push_back(double(i + 1) * fw);
    fs_.mass.push_back(all[i]);
  }
  analysis::JamParams jp;
  jp.t0 = t0;
  const analysis::JamResult jr = analysis::analyse_jams(fs_, jp);
  ASSERT_EQ(jr.jams.size(), 2u);
  EXPECT_NEAR(jr.jams[0].t_start, c.t_start, 1e-12);
  EXPECT_NEAR(jr.jams[0].duration_s, c.t_end - c.t_start, 1e-12);
  ASSERT_EQ(clipper.detector().finished().size(), 2u);
  // Frames: chains on, the jam marker exactly while the jam lasts.
  ASSERT_EQ(seen.size(), 41u);
  // (Online detection sees the end of a jam one analysis window late: the marker may stay on
  // for the frames up to two windows after it.)
  for (const auto& [t, vo] : seen) {
    EXPECT_TRUE(vo.chains);
    const double eps = 1e-9 * t0;
    if (t >= c.t_end - eps && t < c.t_end + 0.02 * t0) continue;
    EXPECT_EQ(vo.jam_active, t >= c.t_start - eps && t < c.t_end - eps) << t / t0;
  }
  // The clip and its index entry.
  EXPECT_EQ(probe(dir + "/jam_000.mp4"), "h264," + std::to_string(W) + "," + std::to_string(H) + ",41");
  const nlohmann::json idx = read_json(dir + "/index.json");
  ASSERT_EQ(idx["clips"].size(), 1u);
  EXPECT_EQ(idx["clips"][0]["file"], "jam_000.mp4");
  EXPECT_NEAR(idx["clips"][0]["t_start"].get<double>(), 60 * fw, 1e-12);
  EXPECT_NEAR(idx["clips"][0]["duration_over_t0"].get<double>(), 0.15, 1e-9);
  fs::remove_all(dir);
}

// ---- Patch overlay, reference image ----------------------------------------------------

TEST(PatchOverlay, EmptyBinsAreTintedOverTheTopView) {
  // A layer 20 D long with a hole over x in [8, 13) D: bins there are empty.
  const double D = 1e-4;
  analysis::Layer layer;
  for (double x = 0.25; x < 20; x += 0.5)
    for (double y = 0.25; y < 10; y += 0.5) {
      if (x > 8 && x < 13) continue;
      layer.x.push_back(x * D);
      layer.y.push_back(y * D);
      layer.z.push_back(0.5 * D);
      layer.volume.push_back(0.5 * D * 0.5 * D * 2 * D * 0.6);
    }
  analysis::PatchParams p;
  p.D = D;
  p.gap_over_D = 2;
  p.x_from_over_D = 0;
  p.x_to_over_D = 20;
  const analysis::PatchResult r = analysis::analyse_patches(layer, p);
  ASSERT_FALSE(r.patches.empty());
  SceneView v;
  v.domain_lo = {0, 0, 0};
  v.domain_hi = {float(20 * D), float(10 * D), float(2 * D)};
  const Camera cam = camera_preset(CameraPreset::Top, v, float(W) / H);
  std::vector<uint8_t> img(size_t(W) * H * 4, 100);
  tint_empty_bins(img, W, H, cam, r, 10 * D, float(2 * D));
  float x = 0, y = 0;
  auto px = [&](float wx, float wy) {
    EXPECT_TRUE(cam.project({wx, wy, float(2 * D)}, W, H, x, y));
    const size_t i = (size_t(y) * W + size_t(x)) * 4;
    return std::array<int, 3>{img[i], img[i + 1], img[i + 2]};
  };
  const auto hole = px(float(10.5 * D), float(5.3 * D)), full = px(float(3.5 * D), float(5.3 * D));
  EXPECT_GT(hole[0], 130);
  EXPECT_LT(hole[1], 80);
  EXPECT_EQ(full, (std::array<int, 3>{100, 100, 100}));
}

TEST(Reference, SyntheticSnapshotFrameMatchesTheCommittedImage) {
  const record::Snapshot s = make_synthetic_snapshot(3000);
  ViewOptions vo;
  vo.chains = true;
  vo.jam_active = true;
  vo.jam_duration_s = 0.2 * s.t0;
  const SceneView v = scene_view_from_snapshot(s, vo);
  ASSERT_FALSE(v.chains.empty());
  const Image img = draw(v, camera_preset(CameraPreset::GapCloseUp, v, renderer().aspect()));
  const std::string ref = std::string(SPREADLAB_REFERENCE_DIR) + "/engine_view_gap.png";
  if (std::getenv("SPREADLAB_UPDATE_REFERENCE")) write_png(ref, W, H, img.px.data());
  int w = 0, h = 0;
  const std::vector<uint8_t> want = read_png(ref, w, h);
  ASSERT_EQ(w, W);
  ASSERT_EQ(h, H);
  double sum = 0;
  int off = 0;
  for (size_t i = 0; i < want.size(); i += 4)
    for (size_t k = 0; k < 3; ++k) {
      const int d = std::abs(int(want[i + k]) - int(img.px[i + k]));
      sum += d;
      off += d > 40;
    }
  EXPECT_LT(sum / double(W * H * 3), 2.0) << "mean difference from " << ref;
  EXPECT_LT(off, W * H / 100) << "pixels far from " << ref;
}
