#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/analysis/cross_run.h"
#include "engine/analysis/run_analysis.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;
namespace fs = std::filesystem;

namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

struct TempRun {
  fs::path dir;
  TempRun() {
    dir = fs::temp_directory_path() / ("spreadlab-test-run-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                       "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempRun() { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
};

// D = 1 mm, gap 1.5 D, a dense layer over x in [0, 40) D with a 5 D hole at x in [20, 25) D.
void write_run(const TempRun& r, double gap = 1.5) {
  const double D = 1e-3;
  r.write("summary.json", "{\"D\": 0.001, \"gap_over_D\": " + std::to_string(gap) +
                              ", \"speed\": 0.08, \"width_over_D\": 10, \"analysis_window\": "
                              "{\"x_from_over_D\": 0, \"x_to_over_D\": 40, \"t_start\": 0, \"t_end\": 0.5}}");
  std::string layer = "x,y,z,volume\n";
  for (int i = 0; i < 80; ++i)
    for (int m = 0; m < 32; ++m) {
      const double x = 0.25 + 0.5 * i, y = 0.15625 + 0.3125 * m;
      if (x >= 20 && x < 25) continue;
      layer += num(x * D) + "," + num(y * D) + ",0," + num(0.1 * D * D * D) + "\n";
    }
  r.write("layer.csv", layer);
  const double t0 = D / 0.08, w = 0.01 * t0;
  std::string flow = "t_start,t_end,mass\n";
  const std::string pat = "1001000001101";
  for (size_t i = 0; i < pat.size(); ++i)
    flow += num(i * w) + "," + num((i + 1) * w) + "," + (pat[i] == '1' ? "1e-9" : "0") + "\n";
  r.write("flow.csv", flow);
}
}  // namespace

TEST(AnalyzeRun, AllAvailableAnalysesAndWarningsForMissingInputs) {
  TempRun r;
  write_run(r);
  OutputSet out = analyse_run(r.dir.string());
  std::map<std::string, std::string> files;
  for (const auto& f : out.files) files[f.name] = f.bytes;
  ASSERT_TRUE(files.count("summary.json"));
  ASSERT_TRUE(files.count("patch_map.png"));
  ASSERT_TRUE(files.count("patches.json"));
  ASSERT_TRUE(files.count("jams.json"));
  auto s = nlohmann::json::parse(files["summary.json"]);
  EXPECT_EQ(s["A4_A5_A9_patches"]["n_patches"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(s["A4_A5_A9_patches"]["longest_over_D"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(s["A4_A5_A9_patches"]["frequency_hz_by_length"]["5.0"].get<double>(), 2.0);  // 1 / 0.5 s
  EXPECT_EQ(s["A6_jams"]["n_jams"].get<int>(), 3);
  EXPECT_NEAR(s["A3_deposit"]["deposited_volume_m3"].get<double>(), 70 * 32 * 0.1e-9, 1e-15);
  bool warned_wake = false;
  for (const auto& w : out.warnings) warned_wake |= w.find("wake.csv") != std::string::npos;
  EXPECT_TRUE(warned_wake);
  EXPECT_FALSE(files.count("fig17_wake.png"));
  // write() puts everything under the folder
  auto paths = out.write((r.dir / "analysis").string());
  EXPECT_EQ(paths.size(), out.files.size());
  EXPECT_TRUE(fs::exists(r.dir / "analysis" / "summary.json"));
}

TEST(AnalyzeRun, BadInputThrowsBeforeAnythingIsWritten) {
  TempRun r;
  write_run(r);
  r.write("flow.csv", "t_start,t_end,mass\n0,1e-4,0\n1e-4,2e-4,abc\n");
  try {
    analyse_run(r.dir.string());
    FAIL() << "no error";
  } catch (const spreadlab::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flow.csv:3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(r.dir / "analysis"));
}

TEST(AnalyzeRun, SummaryKeysAreChecked) {
  TempRun r;
  write_run(r);
  r.write("summary.json", "{\"D\": 0.001, \"speed\": 0.08, \"width_over_D\": 10}");
  try {
    analyse_run(r.dir.string());
    FAIL() << "no error";
  } catch (const spreadlab::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gap_over_D"), std::string::npos) << e.what();
  }
  r.write("summary.json", "{\"D\": 0.001,");
  EXPECT_THROW(analyse_run(r.dir.string()), spreadlab::InputError);
  EXPECT_THROW(analyse_run((r.dir / "nope").string()), spreadlab::InputError);
}

TEST(CrossRun, DepositFitAndCurvesForAllGaps) {
  std::vector<nlohmann::json> runs;
  for (double g : {3.0, 1.5, 2.0, 2.5}) {
    nlohmann::json s;
    s["gap_over_D"] = g;
    s["A3_deposit"] = {{"deposited_volume_m3", 2e-10 * (g - 0.9)}};
    s["A4_A5_A9_patches"] = {{"legends_x_over_D", {100.0, 101.0}},
                             {"frequency_hz_by_length", {{"3.0", 10.0 / g}}},
                             {"probability_by_length", {{"3.0", 1.0}}}};
    s["A6_jams"] = {{"frequency_hz_by_duration", {{{"lo_over_t0", 0.0}, {"hi_over_t0", 0.05}, {"hz", 100.0 / g}}}},
                    {"exp_fit", nullptr}};
    runs.push_back(s);
  }
  OutputSet out = cross_run_analysis(runs);
  std::map<std::string, std::string> files;
  for (const auto& f : out.files) files[f.name] = f.bytes;
  auto sw = nlohmann::json::parse(files.at("sweep_summary.json"));
  EXPECT_NEAR(sw["A3_fit"]["delta_c_over_D"].get<double>(), 0.9, 1e-9);
  EXPECT_NEAR(sw["A3_fit"]["r2"].get<double>(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(sw["runs"][0]["gap_over_D"].get<double>(), 1.5);  // sorted by gap
  EXPECT_TRUE(files.count("deposit_vs_gap.csv"));
  if (out.warnings.empty()) {  // gnuplot present
    EXPECT_TRUE(files.count("fig12_deposit_vs_gap.png"));
    EXPECT_TRUE(files.count("fig14_patch_frequency_by_gap.png"));
    EXPECT_TRUE(files.count("fig16_jams_by_gap.png"));
  }
}
