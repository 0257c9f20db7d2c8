// SpreadingSession: one spreading run that can be stepped by anyone — the batch run
// (run_spreading), the live window and the headless renderer — with the same phases and
// recorders: bed -> lift the blade to the gap -> move at U until the blade's back face has
// passed the end of the layer. Live controls (gap, speed) go through the World's command
// queue and apply between steps.
#pragma once
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/world.h"
#include "engine/record/recorders.h"
#include "engine/record/snapshot.h"
#include "engine/scene/bed.h"
#include "engine/scene/scene.h"
#include "engine/scene/spreading_case.h"

namespace spreadlab::record {

enum class Phase : int32_t { Lift = 0, Spread = 1, Done = 2 };

class SpreadingSession {
 public:
  // Builds the powder, the model and the world (no clumps yet). out_dir "" = write nothing.
  SpreadingSession(const scene::Scene& scene, std::string out_dir);

  // Makes (or loads from the cache) the settled bed and starts the lift. With options.stop or
  // a checkpoint interval the pour saves itself (scene::make_bed); false: it was stopped there
  // and the lift has not begun (start again, in this or a later process, to continue the pour).
  bool start(const scene::ProgressFn& progress = {});
  bool start(const scene::BedOptions& options);
  // A run computed by another code (spreadlab import lammps): the caller has added the bed's
  // clumps to world() (blade down at its start, t = 0); begin_external() starts the lift as
  // start() does, without making the bed. After writing each later state into world().state()
  // (time, step, clump poses and velocities, blade), observe() records it as step() does after
  // a step: a snapshot when due, every recorder, the phase changes. finish() as usual.
  void begin_external(const nlohmann::json& bed_info);
  void observe();

  // Continues from a checkpoint written by checkpoint(); InputError if it does not match.
  void resume(const std::string& checkpoint_path);

  // One time step with the recorders, the phase logic and the snapshots (if out_dir is set).
  void step();
  bool done() const { return phase_ == Phase::Done; }
  Phase phase() const { return phase_; }
  // Fraction of the blade travel done (0 while lifting).
  double progress() const;

  // Live controls: the blade edge moves to the new gap at the lift speed; the speed applies
  // from the next step. The gap also becomes the height below which flow is counted.
  void set_gap(double gap_m);
  void set_speed(double speed);

  // Writes RUNDIR/checkpoint.bin atomically (wall/steps of this session added to the totals).
  void checkpoint(double wall_seconds_this_session, int64_t steps_this_session);
  // Writes the final outputs and summary.json; returns the summary.
  nlohmann::json finish(double wall_seconds_this_session, int64_t steps_this_session);
  // A snapshot of the current state (for the renderer), without writing it.
  Snapshot snapshot() const;

  World& world() { return *world_; }
  const World& world() const { return *world_; }
  const scene::CaseParams& params() const { return c_; }
  const scene::Scene& scene() const { return scene_; }
  const FlowRecorder& flow() const { return flow_; }
  const WakeRecorder& wake() const { return wake_; }
  const std::string& out_dir() const { return out_dir_; }
  std::string checkpoint_path() const;

 private:
  void write_snapshot();
  void begin_lift();     // after the bed: heap_initial.csv, the lift target, the flow recorder
  void sample();         // the recorders on the current state
  void advance_phase();  // lift -> spread -> done

  scene::Scene scene_;
  std::string out_dir_;
  std::unique_ptr<World> world_;
  scene::CaseParams c_;
  std::string scene_hash_;
  FlowRecorder flow_;
  WakeRecorder wake_;
  HeapRecorder heap_;
  ProfileRecorder profiles_;
  Phase phase_ = Phase::Lift;
  int64_t next_snapshot_ = 0;
  double next_snapshot_time_ = 0;
  long last_wake_window_ = -1;
  double wall_before_ = 0;
  int64_t steps_before_ = 0;
  double spread_t_start_ = -1, spread_t_end_ = -1;
  double speed_ = 0;  // the blade speed of the spreading phase (live-controllable)
  nlohmann::json bed_;
  int64_t record_every_ = 10;
  double wake_length_ = 0, wake_height_over_gap_ = 2;
};

}  // namespace spreadlab::record
