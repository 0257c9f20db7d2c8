#include "engine/gap/simulator.h"

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "engine/analysis/csv.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

extern char** environ;

namespace spreadlab::gap {

namespace fs = std::filesystem;

std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("spreadlab") : p.string();
}

void apply_fidelity(scene::Scene& s, const std::string& f) {
  if (f == "paper") return;
  if (f != "fast") throw InputError("--fidelity: unknown tier '" + f + "' (known: fast, paper)");
  for (const char* a : {"powder.clumps=150", "run.layer_length_over_D=10", "run.analysis_length_over_D=8",
                        "domain.length_over_D=40", "output.checkpoint_minutes=1000", "output.snapshot_interval_over_t0=1000"})
    s.set(a);
}

nlohmann::json to_json(const RunObservables& r) {
  nlohmann::json j = {{"gap_over_D", r.gap_over_D}, {"speed", r.speed}, {"window_s", r.window_s}, {"scalar", r.scalar}};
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

EngineSimulator::EngineSimulator(std::string exe, std::string cache_dir, int jobs, int threads, bool keep)
    : exe_(std::move(exe)), cache_(std::move(cache_dir)), jobs_(std::max(1, jobs)), threads_(std::max(1, threads)), keep_(keep) {}

std::string EngineSimulator::entry_dir(const scene::Scene& s) const { return cache_ + "/" + s.hash_of({""}); }

namespace {
int spawn_wait(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}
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
      if (!j.contains("window_s") && fs::exists(entry_dir(scenes[i]) + "/run/summary.json")) {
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
  std::fprintf(stderr, "gap: %s: %zu simulations (%zu cached), %d at a time\n", what.c_str(), todo.size(), cached, jobs_);
  std::atomic<size_t> next{0};
  std::mutex mu;
  size_t done = 0;
  std::string error;
  const auto t_start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (;;) {
      const size_t k = next++;
      if (k >= todo.size()) return;
      {
        std::lock_guard<std::mutex> l(mu);
        if (!error.empty()) return;
      }
      const size_t i = todo[k];
      const std::string dir = entry_dir(scenes[i]);
      fs::create_directories(dir);
      write_file_atomic(dir + "/scene.toml", scenes[i].to_toml());
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = spawn_wait({exe_, "run", dir + "/scene.toml", "--out", dir + "/run", "--threads",
                                 std::to_string(threads_), "--quiet"}, dir + "/run.log");
      std::string err;
      RunObservables r;
      if (rc != 0) {
        err = "simulation failed (exit " + std::to_string(rc) + ", log " + dir + "/run.log): " + tail_of(dir + "/run.log");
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
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::lock_guard<std::mutex> l(mu);
      if (!err.empty()) {
        if (error.empty()) error = err;
        continue;
      }
      out[i] = r;
      ++done;
      ++runs_;
      seconds_per_run_ = seconds_per_run_ == 0 ? secs : 0.7 * seconds_per_run_ + 0.3 * secs;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      const double eta = (el / done) * (todo.size() - done);
      std::fprintf(stderr, "gap: %s: %zu/%zu done (%zu cached), elapsed %.0f s, ETA %.0f s\n", what.c_str(), done,
                   todo.size(), cached, el, eta);
    }
  };
  std::vector<std::thread> th;
  for (int j = 0; j < std::min<int>(jobs_, static_cast<int>(todo.size())); ++j) th.emplace_back(worker);
  for (auto& t : th) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return out;
}

}  // namespace spreadlab::gap
