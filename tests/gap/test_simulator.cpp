// The engine simulator's cache (engine/gap/simulator.cpp): an entry extracted by an older
// vocabulary (no observables_version, or a lower one) is extracted again from its kept run
// directory when it is read, and rewritten; nothing is simulated.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "engine/analysis/csv.h"
#include "engine/gap/observations.h"
#include "engine/gap/simulator.h"
#include "engine/util/atomic_file.h"
#include "tests/gap/fast_scene.h"

using namespace spreadlab;
using nlohmann::json;

TEST(Simulator, AnOlderCacheEntryIsExtractedAgainFromItsRunAndRewritten) {
  namespace fs = std::filesystem;
  const std::string cache = (fs::temp_directory_path() / "spreadlab_test_sim_cache").string();
  fs::remove_all(cache);
  // "/bin/false" as the engine: reading the cache must not run it
  gap::EngineSimulator sim("/bin/false", cache, 1);
  const scene::Scene s = fast_ci_scene();
  const std::string entry = sim.entry_dir(s), run = entry + "/run";
  fs::create_directories(run);
  const double D = 4.5e-5;
  const json summary = {{"D", D}, {"gap_over_D", 2.0}, {"speed", 0.08}, {"width_over_D", 5.0},
                        {"analysis_window", {{"x_from_over_D", 0.0}, {"x_to_over_D", 8.0}, {"t_start", 0.0}, {"t_end", 0.0045}}}};
  write_file_atomic(run + "/summary.json", summary.dump());
  char row[160];
  std::snprintf(row, sizeof row, "%.9g,%.9g,%.9g,%.9g\n", 2 * D, D, 0.5 * D, 3e-14);
  write_file_atomic(run + "/layer.csv", std::string("x,y,z,volume\n") + row);
  // the entry as an older version wrote it: a window, no version, no mean height
  const json old = {{"gap_over_D", 2.0}, {"speed", 0.08}, {"window_s", 0.0045}, {"scalar", {{"coverage", 0.5}}},
                    {"profile", json::object()}};
  write_file_atomic(entry + "/observables.json", old.dump());
  const auto got = sim.run({s}, "test");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(sim.runs_done(), 0);
  ASSERT_TRUE(got[0].scalar.count("layer_mean_height_over_D"));
  EXPECT_NEAR(got[0].scalar.at("layer_mean_height_over_D"), 0.5, 1e-9);
  const json now = json::parse(analysis::read_text_file(entry + "/observables.json"));
  EXPECT_EQ(now.value("observables_version", 0), gap::kObservablesVersion);
  EXPECT_TRUE(now["scalar"].contains("layer_mean_height_over_D"));
  // a current entry is read as it stands
  json edited = now;
  edited["scalar"]["coverage"] = 0.123;
  write_file_atomic(entry + "/observables.json", edited.dump());
  EXPECT_DOUBLE_EQ(sim.run({s}, "test")[0].scalar.at("coverage"), 0.123);
  fs::remove_all(cache);
}
