#include "engine/record/spreading_run.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <omp.h>

#include "engine/core/hash.h"
#include "engine/core/state_io.h"
#include "engine/core/world.h"
#include "engine/record/bytes.h"
#include "engine/record/session.h"
#include "engine/util/stop_signals.h"
#include "engine/record/snapshot.h"
#include "engine/scene/bed.h"
#include "engine/scene/spreading_case.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::record {

namespace {


struct Progress {
  bool tty = false, enabled = true;
  std::chrono::steady_clock::time_point last{};
  void show(const std::string& phase, double f, double eta_s) {
    if (!enabled) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last).count();
    if (since < (tty ? 0.5 : 30.0) && f < 1.0) return;
    last = now;
    char eta[32] = "--";
    if (eta_s >= 0 && std::isfinite(eta_s))
      std::snprintf(eta, sizeof eta, "%dm%02ds", static_cast<int>(eta_s) / 60, static_cast<int>(eta_s) % 60);
    if (tty) {
      const int width = 30, fill = static_cast<int>(f * width);
      std::fprintf(stderr, "\r%-16s [%.*s%*s] %5.1f%% ETA %s   ", phase.c_str(), fill,
                   "##############################", width - fill, "", 100 * f, eta);
      if (f >= 1.0) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "%s: %.1f%% done, ETA %s\n", phase.c_str(), 100 * f, eta);
    }
    std::fflush(stderr);
  }
};

}  // namespace

bool stop_requested() { return StopSignals::requested(); }

RunResult run_spreading(const scene::Scene& sc, const RunOptions& opts) {
  if (opts.out_dir.empty()) throw InputError("run: --out DIR is required");
  const int threads = opts.threads > 0 ? opts.threads : static_cast<int>(sc.integer("run.threads"));
  if (threads > 0) omp_set_num_threads(threads);
  const StopSignals stop_signals;  // before the bed: a signal while pouring stops at the first check
  SpreadingSession session(sc, opts.out_dir);
  Progress prog;
  prog.tty = ::isatty(2) != 0;
  prog.enabled = opts.progress;
  const double ckpt_interval = sc.num("output.checkpoint_minutes") * 60.0;
  // --resume of a run stopped while pouring: there is no run checkpoint yet, the pour continues
  const std::string partial = scene::bed_partial_path(sc);
  const bool pour_saved = std::filesystem::exists(partial);
  if (opts.resume && (std::filesystem::exists(session.checkpoint_path()) || !pour_saved)) {
    session.resume(session.checkpoint_path());
    if (opts.progress)
      std::fprintf(stderr, "resuming at step %lld (t = %.6g s)\n",
                   static_cast<long long>(session.world().state().step), session.world().state().time);
  } else {
    scene::BedOptions bed;
    bed.progress = [&](const std::string& ph, double f) { prog.show(ph, f, -1); };
    bed.checkpoint_seconds = ckpt_interval;
    bed.stop = [&] { return stop_requested(); };
    if (pour_saved && opts.progress)
      std::fprintf(stderr, "continuing the pour saved in %s\n", partial.c_str());
    if (!session.start(bed)) {
      if (opts.progress)
        std::fprintf(stderr, "\ninterrupted while pouring the bed: saved to %s; the same command (or --resume) "
                     "continues it\n", partial.c_str());
      RunResult result;
      result.interrupted = true;
      result.summary = {{"interrupted", true}, {"phase", "pour"}, {"pour_saved", partial}};
      return result;
    }
  }

  const auto t_wall0 = std::chrono::steady_clock::now();
  auto last_ckpt = t_wall0;
  const State& st = session.world().state();
  const int64_t step0 = st.step;
  const double dt = session.world().model().stepping.dt;
  const scene::CaseParams& c = session.params();
  RunResult result;
  while (!session.done()) {
    session.step();
    if ((st.step & 255) != 0 && !session.done()) continue;
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - t_wall0).count();
    const double rate = (st.step - step0) > 0 ? wall / static_cast<double>(st.step - step0) : 0;
    const double steps_left =
        session.phase() == Phase::Lift ? -1 : (c.x_end - st.blade.x_front) / (std::max(st.blade.speed, 1e-12) * dt);
    prog.show("spreading", session.progress(), steps_left >= 0 ? steps_left * rate : -1);
    const bool stop = stop_requested() || (opts.stop_after_steps >= 0 && st.step - step0 >= opts.stop_after_steps);
    if (!session.done() && (stop || std::chrono::duration<double>(now - last_ckpt).count() >= ckpt_interval)) {
      session.checkpoint(wall, st.step - step0);
      last_ckpt = now;
      if (stop) {
        result.interrupted = true;
        if (opts.progress)
          std::fprintf(stderr, "\ninterrupted at step %lld: checkpoint written to %s; continue with --resume\n",
                       static_cast<long long>(st.step), session.checkpoint_path().c_str());
        result.summary = {{"interrupted", true}, {"step", st.step}, {"state_hash", hash_hex(state_hash(st))}};
        return result;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  result.summary = session.finish(wall, st.step - step0);
  return result;
}

}  // namespace spreadlab::record
