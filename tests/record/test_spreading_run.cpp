// The spreading case end to end on a tiny scene: the poured bed rests without overlaps, the
// blade lays a layer whose volume grows with the gap, the flow through the gap sums to the
// layer's mass, snapshots decode, and a run stopped and resumed ends bit-identically.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <omp.h>

#include "engine/analysis/bursts.h"
#include "engine/core/hash.h"
#include "engine/record/session.h"
#include "engine/record/snapshot.h"
#include "engine/record/spreading_run.h"
#include "engine/scene/bed.h"
#include "engine/util/errors.h"

namespace fs = std::filesystem;
using namespace spreadlab;

namespace {

fs::path tmp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("spreadlab_test_record_" + std::to_string(::getpid())) / name;
  fs::create_directories(p);
  return p;
}

// ci.toml made smaller still; the bed cache is private to this test process.
scene::Scene tiny_scene(double gap_over_D = 2.0) {
  scene::Scene s = scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml");
  // the heap (400 clumps, ~86 D^3 of powder) outlasts an 8 D layer at both test gaps
  for (const char* kv : {"powder.clumps=400", "domain.length_over_D=36", "bed.heap_length_over_D=12",
                         "run.layer_length_over_D=8", "run.analysis_length_over_D=6", "bed.settle_max_time=0.03",
                         "run.threads=1"})
    s.set(kv);
  s.set("bed.cache_dir=" + tmp_dir("beds").string());
  s.set("blade.gap_over_D=" + std::to_string(gap_over_D));
  return s;
}

record::RunResult run(const scene::Scene& s, const std::string& name, int64_t stop_after = -1, bool resume = false) {
  record::RunOptions o;
  o.out_dir = tmp_dir(name).string();
  o.progress = false;
  o.stop_after_steps = stop_after;
  o.resume = resume;
  return record::run_spreading(s, o);
}

double layer_volume_in_window(const std::string& dir, double x0, double x1) {
  std::ifstream f(dir + "/layer.csv");
  std::string line;
  std::getline(f, line);
  double v = 0;
  while (std::getline(f, line)) {
    double x, y, z, vol;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &x, &y, &z, &vol) == 4 && x >= x0 && x < x1) v += vol;
  }
  return v;
}

}  // namespace

TEST(SpreadingBed, SettledBedRestsWithoutOverlaps) {
  omp_set_num_threads(1);
  const scene::Scene s = tiny_scene();
  record::SpreadingSession session(s, "");
  session.start();
  const World& w = session.world();
  const State& st = w.state();
  // tolerance: the static overlap of a cohesive contact at this stiffness is ~1e-3 of a radius;
  // 2 % of the smaller radius flags an insertion or settling failure
  double worst = 0;
  for (size_t i = 0; i + 1 < st.nb.start.size(); ++i)
    for (uint32_t k = st.nb.start[i]; k < st.nb.start[i + 1]; ++k) {
      const uint32_t j = st.nb.j[k];
      Vec3 d = st.sphere_pos[i] - st.sphere_pos[j];
      d.y = min_image(d.y, w.model().domain.width);
      const double ov = st.sphere_radius[i] + st.sphere_radius[j] - norm(d);
      worst = std::max(worst, ov / std::min(st.sphere_radius[i], st.sphere_radius[j]));
    }
  EXPECT_LT(worst, 0.02);
  // at rest: the RMS speed is far below the blade speed (a few per cent of U: the heap's
  // surface still creeps after the short settle of this tiny case)
  double v2 = 0;
  for (const auto& v : st.vel) v2 += norm2(v);
  EXPECT_LT(std::sqrt(v2 / st.n_clumps()), 0.05 * s.num("blade.speed"));
  // every clump rests on the base (small ones sit in the grooves, centres a little below the
  // cylinder tops at z = 0, never near the cylinder axes at -D/2) and in front of the blade
  const double D = session.params().D;
  for (const auto& p : st.pos) {
    EXPECT_GT(p.z, -0.1 * D);
    EXPECT_GT(p.x, session.params().x_start);
  }
}

TEST(SpreadingRun, LayerVolumeGrowsWithTheGapAndFlowSumsToTheLayerMass) {
  omp_set_num_threads(1);
  const scene::Scene narrow = tiny_scene(1.5), wide = tiny_scene(2.5);
  const auto a = run(narrow, "gap15").summary, b = run(wide, "gap25").summary;
  const double D = a["D"];
  const double x0 = a["analysis_window"]["x_from_over_D"].get<double>() * D;
  const double x1 = a["analysis_window"]["x_to_over_D"].get<double>() * D;
  const double va = layer_volume_in_window(tmp_dir("gap15").string(), x0, x1);
  const double vb = layer_volume_in_window(tmp_dir("gap25").string(), x0, x1);
  EXPECT_GT(va, 0.0);
  // linear law V ~ (gap - 1.0 D): 3x from 1.5 D to 2.5 D; 1.3x flags a wrong trend or depletion
  EXPECT_GT(vb, 1.3 * va) << "deposited volume must grow with the gap";
  // mass balance: all that crossed the gap plane is behind the blade (within one clump)
  const double max_clump_mass = 7980.0 * 3.1416 / 6 * std::pow(60e-6, 3);
  for (const auto& s : {a, b})
    EXPECT_NEAR(s["flow_mass"].get<double>(), s["layer_mass"].get<double>(), max_clump_mass);
  // the run directory holds what interfaces.md lists
  for (const char* f : {"scene.toml", "summary.json", "layer.csv", "flow.csv", "wake.csv", "wake_detail.csv",
                        "profile_before.csv", "profile_under.csv", "heap.csv", "heap_initial.csv"})
    EXPECT_TRUE(fs::exists(tmp_dir("gap15") / f)) << f;
  // the wake's backward part is a part of p_x: p_x = forward part (>= 0) + backward part (<= 0)
  const auto wake = analysis::read_wake_csv((tmp_dir("gap15") / "wake.csv").string());
  const auto detail = analysis::read_wake_detail_csv((tmp_dir("gap15") / "wake_detail.csv").string());
  ASSERT_EQ(wake.size(), detail.size());
  ASSERT_GT(wake.size(), 10u);
  size_t occupied = 0;
  for (size_t i = 0; i < wake.size(); ++i) {
    EXPECT_EQ(wake.t[i], detail.t[i]);
    EXPECT_LE(detail.px_back[i], std::min(wake.px[i], 0.0) + 1e-12) << i;
    occupied += detail.clumps[i] > 0;
  }
  EXPECT_GT(occupied, 0u) << "the wake region never held a clump";
  const auto snaps = record::list_snapshots(tmp_dir("gap15").string());
  ASSERT_GE(snaps.size(), 2u);
  const record::Snapshot last = record::read_snapshot(snaps.back());
  EXPECT_EQ(last.clumps.size(), a["clumps"].get<size_t>());
  EXPECT_EQ(last.spheres.size(), a["spheres"].get<size_t>());
  EXPECT_FALSE(fs::exists(tmp_dir("gap15") / "checkpoint.bin"));
}

TEST(SpreadingRun, StoppedAndResumedRunEndsBitIdentical) {
  omp_set_num_threads(1);
  const scene::Scene s = tiny_scene(2.0);
  const auto full = run(s, "full").summary;
  const auto part = run(s, "resumed", 3000);
  ASSERT_TRUE(part.interrupted);
  EXPECT_TRUE(fs::exists(tmp_dir("resumed") / "checkpoint.bin"));
  omp_set_num_threads(2);  // resuming on another thread count changes nothing
  const auto rest = run(s, "resumed", -1, true).summary;
  EXPECT_EQ(rest["state_hash"], full["state_hash"]);
  EXPECT_EQ(rest["steps"], full["steps"]);
  // a checkpoint of another scene is refused
  scene::Scene other = s;
  other.set("blade.speed=0.1");
  run(s, "other", 1000);
  EXPECT_THROW(run(other, "other", -1, true), InputError);
  // a checkpoint of an older format is refused with a message that says so
  const fs::path ck = tmp_dir("other") / "checkpoint.bin";
  ASSERT_TRUE(fs::exists(ck));
  std::string bytes;
  {
    std::ifstream in(ck, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[7] = '1';
  std::ofstream(ck, std::ios::binary | std::ios::trunc) << bytes;
  try {
    run(s, "other", -1, true);
    ADD_FAILURE() << "an old checkpoint was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another spreadlab version"), std::string::npos) << e.what();
  }
}

// A pour stopped twice (in the soft pre-settle, then in the relaxation at full stiffness) and
// continued each time by a new session reaches the bed of an uninterrupted pour bit for bit,
// on another thread count, and removes its partial file at the end.
TEST(SpreadingBed, PourStoppedTwiceAndContinuedGivesTheSameBed) {
  omp_set_num_threads(1);
  scene::Scene s = tiny_scene();
  s.set("bed.cache=false");  // every session pours (or continues the saved pour)
  s.set("powder.clumps=100");
  s.set("bed.heap_length_over_D=6");
  s.set("bed.settle_relax_time=0.004");
  s.set("bed.cache_dir=" + tmp_dir("pour").string());
  const std::string partial = scene::bed_partial_path(s);
  // the uninterrupted pour, counting the stop polls of each phase
  std::string phase;
  int soft_polls = 0, relax_polls = 0;
  scene::BedOptions count;
  count.progress = [&](const std::string& ph, double) { phase = ph; };
  count.stop = [&] {
    ++(phase == "settling" ? relax_polls : soft_polls);
    return false;
  };
  record::SpreadingSession full(s, "");
  ASSERT_TRUE(full.start(count));
  const std::string want = hash_hex(state_hash(full.world().state()));
  ASSERT_GE(soft_polls, 2);
  ASSERT_GE(relax_polls, 2);
  EXPECT_FALSE(fs::exists(partial));

  auto stop_at = [&](const std::string& in_phase, int nth) {
    auto polls = std::make_shared<int>(0);
    auto now = std::make_shared<std::string>();
    scene::BedOptions o;
    o.progress = [now](const std::string& ph, double) { *now = ph; };
    o.stop = [=] { return *now == in_phase && ++*polls == nth; };
    return o;
  };
  record::SpreadingSession first(s, "");
  EXPECT_FALSE(first.start(stop_at("pouring (soft)", soft_polls / 2)));
  ASSERT_TRUE(fs::exists(partial));
  omp_set_num_threads(2);
  record::SpreadingSession second(s, "");
  EXPECT_FALSE(second.start(stop_at("settling", 1)));
  ASSERT_TRUE(fs::exists(partial));
  record::SpreadingSession third(s, "");
  ASSERT_TRUE(third.start());
  EXPECT_EQ(hash_hex(state_hash(third.world().state())), want);
  EXPECT_FALSE(fs::exists(partial));
  omp_set_num_threads(1);
}
