#include "app/ui_engine.h"

#include <omp.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include "engine/analysis/layer_csv.h"
#include "engine/analysis/patches.h"
#include "engine/record/session.h"

namespace spreadlab::app {

const char* engine_phase_name(EnginePhase p) {
  switch (p) {
    case EnginePhase::Building: return "building the bed";
    case EnginePhase::Lift: return "lifting the blade";
    case EnginePhase::Spread: return "spreading";
    case EnginePhase::Done: return "done";
    case EnginePhase::Failed: return "failed";
  }
  return "?";
}

namespace {
using Clock = std::chrono::steady_clock;
struct Abort {};  // thrown from the bed's progress callback when the window closes
}  // namespace

// The session and the bookkeeping the engine thread keeps about it.
class SessionHolder {
 public:
  std::unique_ptr<record::SpreadingSession> session;
  EnginePhase phase = EnginePhase::Building;
  std::string status = "building the bed";
  double gap_target = 0, speed_target = 0;
  double spread_t_start = -1;
  Clock::time_point rate_t0 = Clock::now();
  int64_t rate_step0 = 0;
  double rate = 0;
  Clock::time_point last_publish = Clock::now() - std::chrono::hours(1);
};

EngineThread::EngineThread(scene::Scene scene, EngineOptions opt) : scene_(std::move(scene)), opt_(opt) {
  running_ = opt.start_running;
  free_run_ = opt.free_run;
  steps_per_frame_ = std::max(1, opt.steps_per_frame);
  auto f = std::make_shared<EngineFrame>();
  f->status = "building the bed";
  latest_ = f;
  thread_ = std::thread([this] { loop(); });
}

EngineThread::~EngineThread() {
  quit_ = true;
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::shared_ptr<const EngineFrame> EngineThread::latest() const {
  std::lock_guard<std::mutex> lk(frame_mu_);
  return latest_;
}

void EngineThread::set_gap_over_D(double g) {
  {
    std::lock_guard<std::mutex> lk(cmd_mu_);
    gap_cmd_ = g;
  }
  cv_.notify_all();
}

void EngineThread::set_speed(double speed) {
  {
    std::lock_guard<std::mutex> lk(cmd_mu_);
    speed_cmd_ = speed;
  }
  cv_.notify_all();
}

void EngineThread::set_running(bool run) {
  running_ = run;
  cv_.notify_all();
}

void EngineThread::single_step(int n) {
  {
    std::lock_guard<std::mutex> lk(cmd_mu_);
    running_ = false;
    single_steps_ += std::max(1, n);
  }
  cv_.notify_all();
}

void EngineThread::reset() {
  {
    std::lock_guard<std::mutex> lk(cmd_mu_);
    reset_cmd_ = true;
  }
  cv_.notify_all();
}

void EngineThread::on_frame() {
  if (free_run_ || !running_) return;
  {
    std::lock_guard<std::mutex> lk(cmd_mu_);
    const int64_t n = steps_per_frame_.load();
    budget_ = std::min<int64_t>(budget_ + n, 2 * n);  // a slow engine does not build up a backlog
  }
  cv_.notify_all();
}

void EngineThread::publish(SessionHolder& h, bool force) {
  const auto now = Clock::now();
  if (!force && now - h.last_publish < std::chrono::duration<double>(opt_.publish_interval_s)) return;
  h.last_publish = now;
  auto f = std::make_shared<EngineFrame>();
  f->serial = ++serial_;
  f->generation = generation_;
  f->phase = h.phase;
  f->status = h.status;
  f->gap_target = h.gap_target;
  f->speed_target = h.speed_target;
  if (h.session && h.phase != EnginePhase::Building) {
    const record::SpreadingSession& s = *h.session;
    const State& st = s.world().state();
    f->snap = std::make_shared<const record::Snapshot>(s.snapshot());
    f->params = s.params();
    f->step = st.step;
    f->time = st.time;
    f->progress = s.progress();
    f->z_edge = st.blade.z_edge;
    f->blade_speed = st.blade.speed;
    f->n_spheres = st.n_spheres();
    const double dt_wall = std::chrono::duration<double>(now - h.rate_t0).count();
    if (dt_wall >= 1.0) {
      h.rate = static_cast<double>(st.step - h.rate_step0) / dt_wall;
      h.rate_t0 = now;
      h.rate_step0 = st.step;
    }
    f->steps_per_second = h.rate;
    if (h.spread_t_start < 0 && s.phase() != record::Phase::Lift) h.spread_t_start = st.time;
    f->spread_t_start = h.spread_t_start;
    const auto& fl = s.flow();
    f->flow_t_begin = fl.t_begin;
    f->flow_window = fl.window;
    // completed windows only (the last one is still filling)
    const size_t done = fl.window > 0 ? static_cast<size_t>(std::max(0.0, std::floor((st.time - fl.t_begin) / fl.window)))
                                      : 0;
    f->flow_mass.assign(fl.mass.begin(), fl.mass.begin() + static_cast<long>(std::min(done, fl.mass.size())));
    f->flow_mass.resize(done, 0.0);
    f->wake_t = s.wake().t;
    f->wake_px = s.wake().px;
  }
  std::lock_guard<std::mutex> lk(frame_mu_);
  latest_ = std::move(f);
}

void EngineThread::loop() {
  if (opt_.threads > 0) omp_set_num_threads(opt_.threads);
  // Linux: niceness is per thread (setpriority on the thread id); OpenMP threads made from
  // here inherit it. Best effort: a refusal leaves the engine at the window's priority.
  if (opt_.nice != 0) (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), opt_.nice);
  SessionHolder h;
  bool need_build = true;
  while (!quit_) {
    if (need_build) {
      need_build = false;
      ++generation_;
      h = SessionHolder{};
      publish(h, true);
      try {
        h.session = std::make_unique<record::SpreadingSession>(scene_, "");
        h.gap_target = h.session->params().gap;
        h.speed_target = h.session->params().U;
        publish(h, true);
        h.session->start([&](const std::string& phase, double frac) {
          if (quit_) throw Abort{};
          char buf[128];
          std::snprintf(buf, sizeof buf, "building the bed: %s %.0f %%", phase.c_str(), 100 * frac);
          h.status = buf;
          publish(h, false);
        });
        // controls given while the bed was building
        {
          std::lock_guard<std::mutex> lk(cmd_mu_);
          if (gap_cmd_) h.gap_target = *gap_cmd_ * h.session->params().D;
          if (speed_cmd_) h.speed_target = *speed_cmd_;
          gap_cmd_.reset();
          speed_cmd_.reset();
          reset_cmd_ = false;
        }
        if (h.gap_target != h.session->params().gap) h.session->set_gap(h.gap_target);
        if (h.speed_target != h.session->params().U) h.session->set_speed(h.speed_target);
        h.phase = EnginePhase::Lift;
        h.status = engine_phase_name(h.phase);
        h.rate_t0 = Clock::now();
        h.rate_step0 = h.session->world().state().step;
        publish(h, true);
      } catch (const Abort&) {
        return;
      } catch (const std::exception& e) {
        h.session.reset();
        h.phase = EnginePhase::Failed;
        h.status = std::string("failed: ") + e.what();
        publish(h, true);
      }
    }
    // commands
    int64_t todo = 0;
    {
      std::unique_lock<std::mutex> lk(cmd_mu_);
      if (reset_cmd_) {
        reset_cmd_ = false;
        need_build = true;
        budget_ = 0;
        continue;
      }
      if (h.session) {
        if (gap_cmd_) {
          h.gap_target = *gap_cmd_ * h.session->params().D;
          h.session->set_gap(h.gap_target);
        }
        if (speed_cmd_) {
          h.speed_target = *speed_cmd_;
          h.session->set_speed(*speed_cmd_);
        }
      }
      const bool had_cmd = gap_cmd_ || speed_cmd_;
      gap_cmd_.reset();
      speed_cmd_.reset();
      const bool can_step = h.session && !h.session->done();
      if (can_step) {
        if (single_steps_ > 0) {
          todo = single_steps_;
          single_steps_ = 0;
        } else if (running_) {
          if (free_run_) todo = -1;  // until the publish interval
          else {
            todo = budget_;
            budget_ = 0;
          }
        }
      } else {
        single_steps_ = 0;
        budget_ = 0;
      }
      if (todo == 0) {
        if (had_cmd) {
          lk.unlock();
          publish(h, true);
          continue;
        }
        cv_.wait_for(lk, std::chrono::milliseconds(50), [&] {
          return quit_ || reset_cmd_ || gap_cmd_ || speed_cmd_ || single_steps_ > 0 ||
                 (running_ && (free_run_ || budget_ > 0));
        });
        continue;
      }
    }
    // steps, in a chunk no longer than the publish interval (controls stay responsive)
    try {
      const auto t_chunk = Clock::now();
      const auto max_chunk = std::chrono::duration<double>(opt_.publish_interval_s);
      int64_t done_steps = 0;
      while ((todo < 0 || done_steps < todo) && !h.session->done() && !quit_) {
        h.session->step();
        ++done_steps;
        if ((done_steps & 3) == 0 && Clock::now() - t_chunk > max_chunk) break;
      }
      if (todo > done_steps) {  // give back the rest of a paced budget
        std::lock_guard<std::mutex> lk(cmd_mu_);
        budget_ = std::min<int64_t>(budget_ + (todo - done_steps), 2 * steps_per_frame_.load());
      }
      const record::Phase ph = h.session->phase();
      h.phase = ph == record::Phase::Lift ? EnginePhase::Lift
                : ph == record::Phase::Spread ? EnginePhase::Spread
                                              : EnginePhase::Done;
      h.status = engine_phase_name(h.phase);
      publish(h, true);
    } catch (const std::exception& e) {
      h.phase = EnginePhase::Failed;
      h.status = std::string("failed: ") + e.what();
      publish(h, true);
      h.session.reset();
    }
  }
}

std::vector<LiveJam> live_jams(const std::vector<double>& flow_mass, size_t min_windows, size_t skip_leading) {
  std::vector<LiveJam> out;
  min_windows = std::max<size_t>(1, min_windows);
  size_t i = skip_leading;
  const size_t n = flow_mass.size();
  while (i < n) {
    if (flow_mass[i] > 0) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < n && !(flow_mass[j] > 0)) ++j;
    if (j - i >= min_windows) out.push_back({i, j - i, j == n});
    i = j;
  }
  return out;
}

PatchHistogram patch_histogram(const record::Snapshot& snap, double x_from, double critical_gap_over_D) {
  PatchHistogram h;
  const double D = snap.D;
  if (!(D > 0) || !(snap.width > 0)) {
    h.note = "no scene";
    return h;
  }
  const double x_to = snap.blade_x_front - snap.blade_thickness;  // behind the blade's back face
  if (x_to - x_from < 3 * D) {
    h.note = "no layer yet";
    return h;
  }
  const double gap_over_D = snap.gap / D;
  if (gap_over_D <= critical_gap_over_D) {
    h.note = "gap at or below the critical gap";
    return h;
  }
  analysis::Layer layer;
  layer.name = "live layer";
  for (const auto& c : snap.clumps) {
    if (c.pos[0] < x_from || c.pos[0] >= x_to) continue;
    layer.x.push_back(c.pos[0]);
    double y = std::fmod(c.pos[1], snap.width);
    if (y < 0) y += snap.width;
    layer.y.push_back(y);
    layer.z.push_back(c.pos[2]);
    const double d = c.d_v;
    layer.volume.push_back(M_PI / 6.0 * d * d * d);
  }
  analysis::PatchParams p;
  p.D = D;
  p.gap_over_D = gap_over_D;
  p.critical_gap_over_D = critical_gap_over_D;
  p.width_over_D = snap.width / D;
  p.x_from_over_D = x_from / D;
  p.x_to_over_D = x_to / D;
  try {
    const analysis::PatchResult r = analysis::analyse_patches(layer, p);
    h.n_patches = static_cast<int>(r.patches.size());
    h.longest_over_D = r.longest_over_D;
    h.covered_over_D = (x_to - x_from) / D;
    for (const auto& pt : r.patches) {
      const int i = std::max(0, static_cast<int>(std::lround(pt.length_over_D)) - 2);
      if (static_cast<size_t>(i) >= h.counts.size()) h.counts.resize(static_cast<size_t>(i) + 1, 0.f);
      h.counts[static_cast<size_t>(i)] += 1.f;
    }
    if (h.counts.size() < 8) h.counts.resize(8, 0.f);
    if (r.patches.empty()) h.note = "no empty patch";
  } catch (const std::exception& e) {
    h.note = e.what();
  }
  return h;
}

}  // namespace spreadlab::app
