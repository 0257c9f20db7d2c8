// The live engine of `spreadlab view`: a SpreadingSession stepped on its own thread. The UI
// never waits for it: controls are posted (applied between steps), and the engine publishes
// an EngineFrame (snapshot + plot series) every chunk of steps; the UI reads the latest one.
//   EngineThread e(scene, {});      // builds the session (bed from the cache) on the thread
//   e.set_gap(2.0 * D); e.set_running(true);
//   auto f = e.latest();           // shared_ptr<const EngineFrame>, never blocks on stepping
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/record/snapshot.h"
#include "engine/scene/scene.h"
#include "engine/scene/spreading_case.h"

namespace spreadlab::app {

enum class EnginePhase { Building, Lift, Spread, Done, Failed };
const char* engine_phase_name(EnginePhase p);

// What the engine publishes: everything the UI draws, owned by the frame (immutable once out).
struct EngineFrame {
  uint64_t serial = 0;          // increases with every publish
  uint64_t generation = 0;      // increases with every reset (a new session)
  EnginePhase phase = EnginePhase::Building;
  std::string status;           // "building the bed 40 %", an error message...
  std::shared_ptr<const record::Snapshot> snap;  // null while building
  scene::CaseParams params;
  int64_t step = 0;
  double time = 0;              // s
  double progress = 0;          // blade travel 0..1
  double gap_target = 0;        // m, what the blade edge moves to
  double z_edge = 0;            // m, the blade edge height now
  double speed_target = 0;      // m/s
  double blade_speed = 0;       // m/s, now
  double steps_per_second = 0;  // wall-clock rate of the last second
  double spread_t_start = -1;   // s, when the blade started to move (-1: still lifting)
  size_t n_spheres = 0;
  // Mass flow through the gap per window (kg): completed windows only.
  double flow_t_begin = 0, flow_window = 0;
  std::vector<double> flow_mass;
  // Wake momentum p_x / (m0 U) against t.
  std::vector<double> wake_t, wake_px;
};

struct EngineOptions {
  int threads = 1;           // OpenMP threads of the engine (the renderer wants the rest)
  bool start_running = true;
  int steps_per_frame = 20;  // paced mode: steps per UI frame
  bool free_run = false;     // step as fast as possible instead
  double publish_interval_s = 1.0 / 60.0;  // wall time between publishes in a long chunk
  // Niceness of the engine thread (and its OpenMP threads) over the window's: > 0 lets the
  // window's drawing (llvmpipe's threads) go first when they compete for the cores.
  int nice = 0;
};

class EngineThread {
 public:
  EngineThread(scene::Scene scene, EngineOptions opt);
  ~EngineThread();  // stops and joins
  EngineThread(const EngineThread&) = delete;
  EngineThread& operator=(const EngineThread&) = delete;

  std::shared_ptr<const EngineFrame> latest() const;

  // Controls (any thread; applied by the engine between steps).
  void set_gap_over_D(double gap_over_D);  // blade edge height over D (the scene's D)
  void set_speed(double speed);             // m/s
  void set_running(bool run);
  bool running() const { return running_.load(); }
  void single_step(int n = 1);
  void reset();  // rebuild the session from the scene (the bed comes from the cache)
  void set_steps_per_frame(int n) { steps_per_frame_.store(n < 1 ? 1 : n); }
  int steps_per_frame() const { return steps_per_frame_.load(); }
  void set_free_run(bool f) { free_run_.store(f); cv_.notify_all(); }
  bool free_run() const { return free_run_.load(); }
  // The UI calls this once per frame: in paced mode it grants steps_per_frame more steps.
  void on_frame();

  const scene::Scene& scene() const { return scene_; }

 private:
  void loop();
  void publish(class SessionHolder& h, bool force);

  scene::Scene scene_;
  EngineOptions opt_;
  mutable std::mutex frame_mu_;
  std::shared_ptr<const EngineFrame> latest_;
  std::mutex cmd_mu_;
  std::condition_variable cv_;
  std::optional<double> gap_cmd_, speed_cmd_;  // gap over D, m/s
  bool reset_cmd_ = false;
  int single_steps_ = 0;
  int64_t budget_ = 0;
  std::atomic<bool> running_{true}, free_run_{false}, quit_{false};
  std::atomic<int> steps_per_frame_{20};
  uint64_t serial_ = 0, generation_ = 0;
  std::thread thread_;
};

// Jams in a live flow series: maximal runs of consecutive zero-mass windows at least
// `min_windows` long. The last run may be ongoing (it touches the end of the series).
struct LiveJam {
  size_t first = 0, windows = 0;
  bool ongoing = false;
};
std::vector<LiveJam> live_jams(const std::vector<double>& flow_mass, size_t min_windows, size_t skip_leading = 0);

// Patch-length histogram of the layer behind the blade in a snapshot (analysis A5 on the
// clumps with centres in [x_from, blade back face)): counts per length/D (bins of 1 D from 2 D).
struct PatchHistogram {
  std::vector<float> counts;  // index i: length (i + 2) D
  int n_patches = 0;
  double longest_over_D = 0, covered_over_D = 0;
  std::string note;           // why it is empty, if it is
};
PatchHistogram patch_histogram(const record::Snapshot& snap, double x_from, double critical_gap_over_D = 1.0);

}  // namespace spreadlab::app
