#include "engine/record/session.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <omp.h>

#include "engine/core/hash.h"
#include "engine/core/spatial_order.h"
#include "engine/core/state_io.h"
#include "engine/record/bytes.h"
#include "git_commit.h"  // SPREADLAB_GIT_COMMIT (build dir: engine/record/git_commit.cmake)
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::record {

namespace {
// 2: the wake recorder keeps its backward part; 3: the heap recorder
const char kCkptMagic[8] = {'S', 'P', 'L', 'C', 'K', 'P', 'T', '3'};

std::string join(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}
}  // namespace

SpreadingSession::SpreadingSession(const scene::Scene& sc, std::string out_dir)
    : scene_(sc), out_dir_(std::move(out_dir)) {
  const scene::Powder powder = scene::sample_case_powder(scene_);
  world_ = std::make_unique<World>(scene::build_model(scene_, powder));
  c_ = scene::case_params(scene_, world_->model());
  scene_hash_ = scene_.hash_of({""});
  speed_ = c_.U;
  record_every_ = scene_.integer("output.record_every");
  wake_length_ = scene_.num("output.wake_length_over_D") * c_.D;
  wake_height_over_gap_ = scene_.num("output.wake_height_over_gap");
  if (!out_dir_.empty()) {
    make_dirs(out_dir_);
    make_dirs(join(out_dir_, "snapshots"));
    write_file_atomic(join(out_dir_, "scene.toml"), scene_.to_toml(scene::derived_comments(c_)));
  }
}

std::string SpreadingSession::checkpoint_path() const { return join(out_dir_, "checkpoint.bin"); }

bool SpreadingSession::start(const scene::ProgressFn& progress) {
  scene::BedOptions options;
  options.progress = progress;
  return start(options);
}

bool SpreadingSession::start(const scene::BedOptions& options) {
  const scene::BedInfo bed = scene::make_bed(scene_, c_, *world_, options);
  if (bed.interrupted) return false;
  bed_ = {{"from_cache", bed.from_cache}, {"cache_path", bed.cache_path}, {"settle_time", bed.settle_time},
          {"settle_steps", bed.steps}, {"ke_per_clump", bed.ke_per_clump}, {"wall_seconds", bed.wall_seconds},
          {"resumed_pour", bed.resumed}};
  begin_lift();
  return true;
}

void SpreadingSession::begin_external(const nlohmann::json& bed_info) {
  bed_ = bed_info;
  if (!world_->ready()) world_->prepare();
  begin_lift();
}

void SpreadingSession::begin_lift() {
  State& st = world_->state();
  // before anything records a clump index (the flow recorder, heap_initial.csv): from here on a
  // clump's index is its identity for the whole run (off by default: docs/performance.md)
  if (scene_.flag("run.spatial_order")) sort_clumps_spatially(world_->model(), st);
  if (!out_dir_.empty()) write_file_atomic(join(out_dir_, "heap_initial.csv"), heap_csv(world_->model(), st));
  st.blade.target_z_edge = c_.gap;
  st.blade.lift_speed = scene_.num("blade.lift_speed");
  flow_.begin(world_->model(), st, c_.flow_window);
  next_snapshot_time_ = st.time;
}

void SpreadingSession::set_gap(double gap_m) {
  c_.gap = gap_m;
  world_->post_blade_gap(gap_m);
}

void SpreadingSession::set_speed(double speed) {
  speed_ = speed;
  if (phase_ == Phase::Spread) world_->post_blade_speed(speed);
}

double SpreadingSession::progress() const {
  if (phase_ == Phase::Lift) return 0.0;
  if (phase_ == Phase::Done) return 1.0;
  const double travel = c_.x_end - c_.x_start;
  return std::clamp((world_->state().blade.x_front - c_.x_start) / travel, 0.0, 1.0);
}

Snapshot SpreadingSession::snapshot() const {
  const SnapshotMeta meta{c_.D, c_.U, c_.gap, c_.t0, c_.width, c_.length, c_.cylinder_d};
  return make_snapshot(world_->model(), world_->state(), meta);
}

void SpreadingSession::write_snapshot() {
  if (!out_dir_.empty()) {
    const Snapshot snap = snapshot();
    char name[64];
    std::snprintf(name, sizeof name, "snapshots/snap_%06lld", static_cast<long long>(next_snapshot_));
    write_file_atomic(join(out_dir_, std::string(name) + ".bin"), encode_snapshot(snap));
    if (scene_.flag("output.vtk")) write_file_atomic(join(out_dir_, std::string(name) + ".vtp"), snapshot_vtp(snap));
  }
  ++next_snapshot_;
  next_snapshot_time_ += c_.snapshot_interval;
}

void SpreadingSession::step() {
  if (phase_ == Phase::Done) return;
  State& st = world_->state();
  const Model& m = world_->model();
  if (st.time + 0.5 * m.stepping.dt >= next_snapshot_time_) write_snapshot();
  world_->step();
  if (st.step % record_every_ == 0) sample();
  advance_phase();
}

void SpreadingSession::observe() {
  if (phase_ == Phase::Done) return;
  const State& st = world_->state();
  world_->invalidate();
  if (st.time + 0.5 * world_->model().stepping.dt >= next_snapshot_time_) {
    world_->prepare();  // sphere positions and contacts of the imported poses
    write_snapshot();
  }
  sample();
  advance_phase();
}

void SpreadingSession::sample() {
  State& st = world_->state();
  const Model& m = world_->model();
  flow_.sample(m, st);
  profiles_.sample(m, st, c_);
  const long w = static_cast<long>(std::floor((st.time - flow_.t_begin) / c_.flow_window));
  if (w != last_wake_window_) {
    wake_.sample(m, st, c_, wake_length_, wake_height_over_gap_ * st.blade.z_edge);
    heap_.sample(m, st, c_);
    last_wake_window_ = w;
  }
}

void SpreadingSession::advance_phase() {
  State& st = world_->state();
  if (phase_ == Phase::Lift && st.blade.z_edge == st.blade.target_z_edge) {
    phase_ = Phase::Spread;
    st.blade.speed = speed_;
    spread_t_start_ = st.time;
  } else if (phase_ == Phase::Spread && st.blade.x_front >= c_.x_end) {
    phase_ = Phase::Done;
    spread_t_end_ = st.time;
  }
}

void SpreadingSession::checkpoint(double wall, int64_t steps) {
  if (out_dir_.empty()) return;
  std::string out(kCkptMagic, 8);
  put_pod<uint64_t>(out, scene_hash_.size());
  put_bytes(out, scene_hash_.data(), scene_hash_.size());
  put_pod(out, phase_);
  put_pod(out, next_snapshot_);
  put_pod(out, next_snapshot_time_);
  put_pod(out, last_wake_window_);
  put_pod(out, wall_before_ + wall);
  put_pod(out, steps_before_ + steps);
  put_pod(out, spread_t_start_);
  put_pod(out, spread_t_end_);
  put_pod(out, speed_);
  put_pod(out, c_.gap);
  const std::string bed = bed_.dump();
  put_pod<uint64_t>(out, bed.size());
  put_bytes(out, bed.data(), bed.size());
  flow_.save(out);
  wake_.save(out);
  heap_.save(out);
  profiles_.save(out);
  write_state(world_->state(), out);
  put_pod(out, fnv64(out.data(), out.size()));
  write_file_atomic(checkpoint_path(), out);
}

void SpreadingSession::resume(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": no checkpoint to resume from");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string in = ss.str();
  if (in.size() >= 16 && in.compare(0, 7, std::string(kCkptMagic, 7)) == 0 && in[7] != kCkptMagic[7])
    throw InputError(path + ": a checkpoint of another spreadlab version (format " + std::string(1, in[7]) + ", this one reads " +
                     std::string(1, kCkptMagic[7]) + "): run again without --resume");
  if (in.size() < 16 || in.compare(0, 8, std::string(kCkptMagic, 8)) != 0)
    throw InputError(path + ": not a spreadlab checkpoint");
  uint64_t sum = 0;
  std::memcpy(&sum, in.data() + in.size() - 8, 8);
  if (sum != fnv64(in.data(), in.size() - 8)) throw InputError(path + ": checkpoint checksum mismatch (corrupt file)");
  size_t pos = 8;
  uint64_t n = 0;
  get_pod(in, pos, n, path);
  if (n > 64) throw InputError(path + ": corrupt checkpoint");
  std::string h(n, '\0');
  get_bytes(in, pos, h.data(), n, path);
  if (h != scene_hash_)
    throw InputError(path + ": the checkpoint belongs to another scene (the scene or --set values changed)");
  get_pod(in, pos, phase_, path);
  get_pod(in, pos, next_snapshot_, path);
  get_pod(in, pos, next_snapshot_time_, path);
  get_pod(in, pos, last_wake_window_, path);
  get_pod(in, pos, wall_before_, path);
  get_pod(in, pos, steps_before_, path);
  get_pod(in, pos, spread_t_start_, path);
  get_pod(in, pos, spread_t_end_, path);
  get_pod(in, pos, speed_, path);
  get_pod(in, pos, c_.gap, path);
  get_pod(in, pos, n, path);
  if (n > in.size() - pos) throw InputError(path + ": corrupt checkpoint");
  bed_ = nlohmann::json::parse(in.substr(pos, n));
  pos += n;
  flow_.load(in, pos, path);
  wake_.load(in, pos, path);
  heap_.load(in, pos, path);
  profiles_.load(in, pos, path);
  read_state(in, pos, world_->state(), path);
  if (world_->state().n_clumps() != world_->model().types.size())
    throw InputError(path + ": the checkpoint's clumps do not match the scene's powder");
  world_->set_ready();
}

nlohmann::json SpreadingSession::finish(double wall_session, int64_t steps_session) {
  write_snapshot();
  const Model& m = world_->model();
  const State& st = world_->state();
  const double wall = wall_before_ + wall_session;
  const int64_t steps = steps_before_ + steps_session;
  if (!out_dir_.empty()) {
    write_file_atomic(join(out_dir_, "layer.csv"), layer_csv(m, st));
    write_file_atomic(join(out_dir_, "heap.csv"), heap_csv(m, st));
    write_file_atomic(join(out_dir_, "flow.csv"), flow_.csv(st.time));
    write_file_atomic(join(out_dir_, "wake.csv"), wake_.csv());
    write_file_atomic(join(out_dir_, "wake_detail.csv"), wake_.detail_csv());
    write_file_atomic(join(out_dir_, "heap_angle.csv"), heap_.csv());
    write_file_atomic(join(out_dir_, "profile_before.csv"), profiles_.before_csv(c_));
    write_file_atomic(join(out_dir_, "profile_under.csv"), profiles_.under_csv(c_));
  }
  // the analysed window in time: when the blade front crossed the analysed part of the layer
  const double t_a0 = spread_t_start_ + (c_.x_window_from - c_.x_start) / c_.U;
  const double t_a1 = spread_t_start_ + (c_.x_window_to - c_.x_start) / c_.U;
  double layer_mass = 0;
  for (size_t k = 0; k < st.n_clumps(); ++k)
    if (st.pos[k].x < st.blade.x_front) layer_mass += m.types[static_cast<size_t>(st.clump_type[k])].mass;
  nlohmann::json s;
  s["clumps"] = st.n_clumps();
  s["spheres"] = st.n_spheres();
  s["steps"] = steps;
  s["dt"] = m.stepping.dt;
  s["wall_seconds"] = wall;
  s["sphere_steps_per_second"] =
      wall > 0 ? static_cast<double>(st.n_spheres()) * static_cast<double>(steps) / wall : 0.0;
  s["threads"] = omp_get_max_threads();
  s["list_builds"] = st.nb.builds;
  s["list_skin_m"] = st.nb.skin;  // the last build's (run.skin_tune: the tuner's)
  if (m.stepping.skin_tune) s["skin_trials"] = world_->skin_tuner().trials();
  s["state_hash"] = hash_hex(state_hash(st));
  s["commit"] = SPREADLAB_GIT_COMMIT;  // the source the run was built from (git_commit.h)
  s["D"] = c_.D;
  s["gap_over_D"] = c_.gap / c_.D;
  s["speed"] = c_.U;
  s["t0"] = c_.t0;
  s["width_over_D"] = c_.width / c_.D;
  s["length_over_D"] = c_.length / c_.D;
  s["critical_gap_over_D"] = 1.0;
  s["flow_window_s"] = c_.flow_window;
  s["m0"] = c_.m0;
  s["density"] = m.materials[0].rho;
  s["analysis_window"] = {{"x_from_over_D", c_.x_window_from / c_.D}, {"x_to_over_D", c_.x_window_to / c_.D},
                          {"t_start", t_a0}, {"t_end", t_a1}};
  s["spread_time_s"] = t_a1 - t_a0;
  s["gamma_scaled"] = c_.gamma;
  s["E"] = c_.E;
  s["rayleigh_time"] = c_.rayleigh;
  s["layer_mass"] = layer_mass;
  s["flow_mass"] = flow_.total_mass();
  s["bed"] = bed_;
  s["contact_law"] = m.law.description;
  s["final_time"] = st.time;
  s["seed"] = scene_.integer("run.seed");
  if (!out_dir_.empty()) {
    write_file_atomic(join(out_dir_, "summary.json"), s.dump(2) + "\n");
    std::error_code ec;
    std::filesystem::remove(checkpoint_path(), ec);
  }
  return s;
}

}  // namespace spreadlab::record
