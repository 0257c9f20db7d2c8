// World: a Model (constant while stepping) and its State, and the step as a short list of
// named stages. Commands from other threads (the live window's gap and speed sliders) are
// queued and applied between steps, never written into State from outside.
#pragma once
#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

#include "engine/core/close_list.h"
#include "engine/core/loop_split.h"
#include "engine/core/model.h"
#include "engine/core/skin_tuner.h"
#include "engine/core/state.h"

namespace spreadlab {

class World {
 public:
  explicit World(Model model);  // calls model.finalize()

  const Model& model() const { return model_; }
  const State& state() const { return state_; }
  State& state() { return state_; }

  // Adds a clump of type `type` with its centre of mass at pos; returns its index.
  int add_clump(int type, const Vec3& pos, const Quat& q = {}, const Vec3& vel = {},
                const Vec3& omega = {});

  // One time step:
  //   apply_commands, integrate_first_half, move_geometry, update_spheres, update_neighbours,
  //   compute_contacts, reduce_to_clumps, integrate_second_half, check_state (a clump over the
  //   speed limit for kOverSpeedSteps in a row, kHardSpeedFactor over it, or not finite).
  void step();
  void run(int64_t steps);

  // Recomputes sphere positions, the neighbour list and the forces of the current state
  // (after adding clumps or loading a state). step() does it on its own when needed.
  void prepare();
  // Marks derived data stale (after editing State directly, e.g. removing clumps).
  void invalidate() {
    ready_ = false;
    close_ = CloseList{};
  }
  // Declares that State (loaded from a checkpoint or cache) already holds the forces and
  // contact history of its positions. Re-evaluating them instead would advance the tangential
  // springs a second time and break bit-identical resumes.
  // (A state without the clumps' stored loads that the model needs gets them summed from its
  // sphere forces: size_clump_loads.)
  void set_ready();
  bool ready() const { return ready_; }
  // The threads' shares of the step's loops (speed only; loop_split.h). Tests force cuts here.
  StepSplits& splits() { return splits_; }
  // The widest lanes of the sphere-sphere contacts (Stepping::contact_lane_width; speed only,
  // the same bits at every width): the bench's --contact-lanes.
  void set_contact_lane_width(int width) { model_.stepping.contact_lane_width = width; }
  // The close list the pair rows test (close_list.h; speed only). Tests and the bench read it.
  const CloseList& close_list() const { return close_; }
  // The skin's tuner (Stepping::skin_tune; speed only). Tests and the bench read it.
  const SkinTuner& skin_tuner() const { return skin_tuner_; }

  // Thread-safe blade commands, applied at the start of the next step.
  void post_blade_gap(double z_edge);   // m, the edge moves there at the blade's lift speed
  void post_blade_speed(double speed);  // m/s, from the next step on

 private:
  void apply_commands();
  void start_skin_tuner();
  double skin_for_build();  // the skin of a list built now (the tuner's, or the model's)

  Model model_;
  State state_;
  bool ready_ = false;
  StepSplits splits_;
  CloseList close_;
  SkinTuner skin_tuner_;
  int64_t steps_over_ = 0;  // steps in a row with a clump over the speed limit (check_state)
  struct Command {
    enum Kind { Gap, Speed } kind;
    double value;
  };
  std::mutex cmd_mutex_;
  std::vector<Command> cmds_;
  std::atomic<bool> has_cmds_{false};
};

// Sizes the rolling springs (NeighbourList::roll, State::walls.roll) to the law: one per entry
// and wall slot when it has a rolling model, none otherwise. Cheap when they fit already.
void size_rolling_springs(const Model& model, State& state);
// Moves the blade by one step: x at its speed, the edge towards its target height.
void move_geometry(const Model& model, State& state);
// A runaway is told from an excursion by how long it lasts: a clump squeezed out from under the
// blade snaps free at about its limit and is slowed by its next collisions within a few hundred
// steps (the paper's full case: 8.6 m/s = 108 U for ~200 steps, back to 0.05 m/s in 3,000;
// docs/performance.md, session 30), while a numerical blow-up grows on to NaN. So a clump over
// Stepping::max_speed is a blow-up once some clump has been over it for this many steps in a
// row, or at once when it is kHardSpeedFactor times over it or its state is not finite.
inline constexpr int64_t kOverSpeedSteps = 1000;
inline constexpr double kHardSpeedFactor = 10.0;
// Stops the run on NaN or a runaway speed: BlowUpError naming the step, the clump and a hint.
// steps_over: the steps in a row, this one included, in which some clump was over the limit
// (World counts them; a resumed run counts from 0 again).
void check_state(const Model& model, const State& state, int64_t steps_over);

}  // namespace spreadlab
