#include "engine/gap/simulator.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "engine/analysis/csv.h"
#include "engine/core/results_version.h"
#include "engine/gap/bed_waves.h"
#include "engine/scene/bed.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::gap {

namespace fs = std::filesystem;

std::string self_exe() { return batch::self_exe(); }

void apply_fidelity(scene::Scene& s, const std::string& f) {
  if (f == "paper") return;
  if (f != "fast") throw InputError("--fidelity: unknown tier '" + f + "' (known: fast, paper)");
  // A narrow periodic strip (5 D) with a short pour region (4 D), so that 150 clumps make a heap
  // ~3 D high that the blade really pushes at gaps of 1.5-2.5 D. (At the scene's 10 D x 12 D the
  // same clumps poured a bed 0.9 D thick, under every gap: the blade skimmed it, 149 of 150
  // clumps stayed where they were poured, and no effect moved the observables beyond noise.)
  for (const char* a : {"powder.clumps=150", "run.layer_length_over_D=10", "run.analysis_length_over_D=8",
                        "domain.length_over_D=40", "domain.width_over_D=5", "bed.heap_length_over_D=4",
                        "output.checkpoint_minutes=1000", "output.snapshot_interval_over_t0=1000"})
    s.set(a);
}

nlohmann::json to_json(const RunObservables& r) {
  nlohmann::json j = {{"gap_over_D", r.gap_over_D}, {"speed", r.speed}, {"window_s", r.window_s}, {"scalar", r.scalar},
                      {"observables_version", kObservablesVersion}};
  nlohmann::json p = nlohmann::json::object();
  for (const auto& [obs, m] : r.profile) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& [at, v] : m) a.push_back({at, v});
    p[obs] = a;
  }
  j["profile"] = p;
  return j;
}

RunObservables run_observables_from_json(const nlohmann::json& j) {
  RunObservables r;
  r.gap_over_D = j.at("gap_over_D");
  r.speed = j.at("speed");
  r.window_s = j.value("window_s", 0.0);
  for (auto it = j.at("scalar").begin(); it != j.at("scalar").end(); ++it) r.scalar[it.key()] = it.value();
  for (auto it = j.at("profile").begin(); it != j.at("profile").end(); ++it)
    for (const auto& pv : it.value()) r.profile[it.key()][pv[0].get<double>()] = pv[1].get<double>();
  return r;
}

EngineSimulator::EngineSimulator(std::string exe, std::string cache_dir, int jobs, int threads, bool keep,
                                 std::shared_ptr<batch::Scheduler> scheduler)
    : exe_(std::move(exe)), cache_(std::move(cache_dir)), jobs_(std::max(1, jobs)), threads_(std::max(1, threads)), keep_(keep),
      sched_(scheduler ? std::move(scheduler) : std::make_shared<batch::LocalScheduler>(jobs_)) {}

// keyed by the whole scene and the engine's results version (a simulation another version ran
// is not this version's result: engine/core/results_version.h)
std::string EngineSimulator::entry_dir(const scene::Scene& s) const {
  return cache_ + "/" + s.hash_of({""}, results_salt());
}

namespace {
std::string tail_of(const std::string& path) {
  std::string t;
  try {
    t = analysis::read_text_file(path);
  } catch (...) {
    return "";
  }
  if (t.size() > 400) t = t.substr(t.size() - 400);
  for (char& c : t)
    if (c == '\n') c = ' ';
  return t;
}
}  // namespace

std::vector<RunObservables> EngineSimulator::run(const std::vector<scene::Scene>& scenes, const std::string& what) {
  std::vector<RunObservables> out(scenes.size());
  std::vector<size_t> todo;
  for (size_t i = 0; i < scenes.size(); ++i) {
    const std::string f = entry_dir(scenes[i]) + "/observables.json";
    if (fs::exists(f)) {
      const auto j = nlohmann::json::parse(analysis::read_text_file(f));
      // an older entry (no window, or an older vocabulary): extracted again from its run
      const bool old = !j.contains("window_s") || j.value("observables_version", 1) < kObservablesVersion;
      if (old && fs::exists(entry_dir(scenes[i]) + "/run/summary.json")) {
        out[i] = observe_run_dir(entry_dir(scenes[i]) + "/run");  // an older entry: re-extract
        write_file_atomic(f, to_json(out[i]).dump(1) + "\n");
      } else {
        out[i] = run_observables_from_json(j);
      }
    } else {
      todo.push_back(i);
    }
  }
  const size_t cached = scenes.size() - todo.size();
  if (todo.empty()) {
    std::fprintf(stderr, "gap: %s: %zu simulations, all cached\n", what.c_str(), scenes.size());
    return out;
  }
  if (sched_->name() == "local")
    std::fprintf(stderr, "gap: %s: %zu simulations (%zu cached), %d at a time\n", what.c_str(), todo.size(), cached,
                 sched_->slots());
  else
    std::fprintf(stderr, "gap: %s: %zu simulations (%zu cached) as a %s job array\n", what.c_str(), todo.size(), cached,
                 sched_->name().c_str());
  // runs sharing an uncached bed: one pours it first, the others start after (bed_waves.h)
  std::vector<std::string> bed_keys;
  std::vector<bool> bed_cached;
  for (const size_t i : todo) {
    const bool shared = scenes[i].flag("bed.cache");
    bed_keys.push_back(shared ? scene::bed_cache_key(scenes[i]) : "");
    bed_cached.push_back(shared && fs::exists(scene::bed_cache_path(scenes[i])));
  }
  size_t done = 0;
  std::string error;
  const auto t_start = std::chrono::steady_clock::now();
  for (const auto& wave_pos : bed_waves(bed_keys, bed_cached)) {
    std::vector<size_t> wave;
    for (const size_t p : wave_pos) wave.push_back(todo[p]);
    std::vector<batch::Task> tasks;
    for (const size_t i : wave) {
      const std::string dir = fs::absolute(entry_dir(scenes[i])).string();
      fs::create_directories(dir);
      write_file_atomic(dir + "/scene.toml", scenes[i].to_toml());
      batch::Task t;
      t.name = fs::path(dir).filename().string();  // the entry's key
      t.log = dir + "/run.log";
      t.append_log = false;
      t.commands.push_back({exe_, "run", dir + "/scene.toml", "--out", dir + "/run", "--threads", std::to_string(threads_), "--quiet"});
      tasks.push_back(std::move(t));
    }
    batch::Events ev;
    ev.stop = [&] { return error.empty() ? 0 : 1; };  // after a failure: start nothing more
    ev.finished = [&](size_t k, const batch::TaskResult& res) {
      const size_t i = wave[k];
      const std::string dir = entry_dir(scenes[i]);
      std::string err;
      RunObservables r;
      if (res.code != 0) {
        err = "simulation failed (" + (res.code < 0 ? std::string("ended without a result") : "exit " + std::to_string(res.code)) +
              ", log " + dir + "/run.log" + (res.note.empty() ? "" : ", " + res.note) + "): " + tail_of(dir + "/run.log");
      } else {
        try {
          r = observe_run_dir(dir + "/run");
          write_file_atomic(dir + "/observables.json", to_json(r).dump(1) + "\n");
          if (!keep_) {
            std::error_code ec;
            fs::remove_all(dir + "/run/snapshots", ec);
          }
        } catch (const std::exception& e) {
          err = std::string("analysis of ") + dir + "/run failed: " + e.what();
        }
      }
      if (!err.empty()) {
        if (error.empty()) error = err;
        return;
      }
      out[i] = r;
      ++done;
      ++runs_;
      seconds_per_run_ = seconds_per_run_ == 0 ? res.seconds : 0.7 * seconds_per_run_ + 0.3 * res.seconds;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      const double eta = (el / done) * (todo.size() - done);
      std::fprintf(stderr, "gap: %s: %zu/%zu done (%zu cached), elapsed %.0f s, ETA %.0f s\n", what.c_str(), done,
                   todo.size(), cached, el, eta);
    };
    const bool all = sched_->run(tasks, ev);
    if (!all && error.empty()) throw std::runtime_error("gap: " + what + ": the simulations did not all end");
    if (!error.empty()) throw std::runtime_error(error);
  }
  return out;
}

}  // namespace spreadlab::gap
