// spreadlab sweep SCENE.toml --set-list KEY=V1,V2,... [--set-list ...] [--set KEY=VALUE]...
//                 [--jobs N] [--threads-per-run T] --out DIR
// One run per value (several --set-list keys: their cartesian product), each a child process
// of this executable (`run SCENE --set ... --threads T --out DIR/<key>=<value>`), N at a time;
// then `analyze` of each run (also child processes) and the cross-run analyses (A3 fit, curves
// of all runs on one plot) into DIR/.
//   DIR/<key>=<value>[,<key2>=<value2>...]/  the run directories
//   DIR/logs/<run>.log                       each child's output (run, then analyze)
//   DIR/sweep.json                           the sweep: scene, sets, runs with status and state hash
//   DIR/sweep_summary.json, deposit_vs_gap.csv, fig*.png   the cross-run analyses
// Every scene value is checked before anything starts (bad input: exit 2, nothing written).
// Rerunning the same command resumes: runs with summary.json are skipped, runs with a
// checkpoint continue with --resume, analyses newer than their run are kept. A changed scene
// or --set for an existing run name is an error (use another --out). SIGINT/SIGTERM are passed
// to the running children (each writes a checkpoint); the sweep then exits with status 3.
// Exit status 1 when a run failed (the others are still analysed), 0 when all succeeded.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "engine/util/stop_signals.h"
#include "engine/analysis/cross_run.h"
#include "engine/scene/scene.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

extern char** environ;

namespace spreadlab::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string scene, out;
  std::vector<std::string> set_lists, sets;
  int jobs = 0, threads = 1;
  bool quiet = false;
};

struct Axis {
  std::string key;
  std::vector<std::string> values;
};

// Splits "V1,V2,..." at commas outside [] and quotes (so array values like [1,2] stay whole).
std::vector<std::string> split_values(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur.push_back(c);
  }
  out.push_back(cur);
  for (auto& v : out) {
    const size_t b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t");
    v = b == std::string::npos ? "" : v.substr(b, e - b + 1);
  }
  return out;
}

Axis parse_axis(const std::string& spec) {
  const std::string origin = "--set-list " + spec;
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(origin + ": expected KEY=V1,V2,...");
  Axis a;
  a.key = spec.substr(0, eq);
  if (!scene::find_key(a.key)) {
    const std::string dym = scene::did_you_mean(a.key);
    throw InputError(origin + ": unknown key '" + a.key + "'" + (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
  }
  std::set<std::string> seen;
  for (auto& v : split_values(spec.substr(eq + 1))) {
    if (v.empty()) throw InputError(origin + ": empty value in the list");
    if (!seen.insert(v).second) throw InputError(origin + ": value '" + v + "' is listed twice");
    a.values.push_back(v);
  }
  return a;
}

// A run directory name part: the value with characters unsafe in a file name replaced.
std::string safe_name(const std::string& s) {
  std::string r;
  for (char c : s) r.push_back((c == '/' || c == '\\' || c == ' ' || c == '"' || c == '\'' || c == '\0') ? '_' : c);
  return r;
}

struct Job {
  std::string name;                       // "<key>=<value>[,<key>=<value>...]"
  std::vector<std::string> assignments;   // "--set" values of the sweep axes
  std::string scene_hash;                 // every scene value of this run
  std::string dir, log;
  std::string status = "pending";         // pending, skipped, resumed, running, done, failed, interrupted
  std::string state_hash;
  pid_t pid = -1;
  bool analyzing = false;
  std::chrono::steady_clock::time_point started;
};


int default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

// Starts `/proc/self/exe ARGS...` with stdout and stderr appended to `log`, stdin from /dev/null.
pid_t spawn_self(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  static char self[] = "/proc/self/exe";
  argv.push_back(self);
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(std::string("sweep: cannot start a child process: ") + std::strerror(rc));
  return pid;
}

std::string last_line(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff from = size > 4096 ? size - 4096 : 0;
  f.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (char& c : tail)
    if (c == '\r') c = '\n';
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == ' ')) tail.pop_back();
  const size_t nl = tail.rfind('\n');
  return nl == std::string::npos ? tail : tail.substr(nl + 1);
}

std::string read_hash(const std::string& summary_path) {
  try {
    std::ifstream f(summary_path);
    const auto j = nlohmann::json::parse(f);
    return j.value("state_hash", "");
  } catch (const std::exception&) {
    return "";
  }
}

bool newer_or_same(const std::string& a, const std::string& b) {
  std::error_code e1, e2;
  const auto ta = fs::last_write_time(a, e1), tb = fs::last_write_time(b, e2);
  return !e1 && !e2 && ta >= tb;
}

class Sweep {
 public:
  explicit Sweep(const SweepArgs& a) : a_(a) {}

  int run() {
    prepare();  // every InputError happens here, before anything is written
    make_dirs(a_.out);
    make_dirs(a_.out + "/logs");
    write_manifest();
    say("sweep: %zu runs, %d at a time, %d thread%s each -> %s", jobs_.size(), jobs_count_, a_.threads,
        a_.threads == 1 ? "" : "s", a_.out.c_str());
    const StopSignals stop_signals;

    run_phase(false);
    if (interrupted_) {
      write_manifest();
      say("sweep: interrupted; checkpoints written; rerun the same command to resume");
      throw CLI::RuntimeError(3);
    }
    run_phase(true);
    write_manifest();
    if (interrupted_) {
      say("sweep: interrupted during the analyses; rerun the same command to finish");
      throw CLI::RuntimeError(3);
    }
    cross_run();
    size_t failed = 0;
    for (const auto& j : jobs_) failed += j.status == "failed";
    if (failed > 0) {
      std::string names;
      for (const auto& j : jobs_)
        if (j.status == "failed") names += (names.empty() ? "" : ", ") + j.name;
      throw std::runtime_error("sweep: " + std::to_string(failed) + " of " + std::to_string(jobs_.size()) +
                               " runs failed (" + names + "); see " + a_.out + "/logs/");
    }
    say("sweep: finished %zu runs -> %s", jobs_.size(), a_.out.c_str());
    return 0;
  }

 private:
  template <typename... T>
  void say(const char* fmt, T... args) {
    if (a_.quiet) return;
    std::fprintf(stderr, fmt, args...);
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }

  void prepare() {
    if (a_.set_lists.empty()) throw InputError("sweep: at least one --set-list KEY=V1,V2,... is required");
    if (a_.jobs < 0) throw InputError("sweep: --jobs must be >= 1");
    if (a_.threads < 1) throw InputError("sweep: --threads-per-run must be >= 1");
    jobs_count_ = a_.jobs > 0 ? a_.jobs : std::max(1, default_jobs() / a_.threads);
    std::error_code ec;
    scene_path_ = fs::absolute(a_.scene, ec).string();
    if (ec) scene_path_ = a_.scene;
    base_ = scene::Scene::load(a_.scene);
    for (const auto& s : a_.sets) base_.set(s);
    std::set<std::string> keys;
    for (const auto& s : a_.set_lists) {
      Axis ax = parse_axis(s);
      if (!keys.insert(ax.key).second) throw InputError("--set-list " + s + ": key '" + ax.key + "' is swept twice");
      for (const auto& set : a_.sets)
        if (set.substr(0, set.find('=')) == ax.key)
          throw InputError("--set " + set + ": key '" + ax.key + "' is also swept by --set-list");
      axes_.push_back(std::move(ax));
    }
    // Cartesian product, the first axis varying slowest.
    std::vector<size_t> idx(axes_.size(), 0);
    while (true) {
      Job j;
      scene::Scene sc = base_;
      for (size_t k = 0; k < axes_.size(); ++k) {
        const std::string as = axes_[k].key + "=" + axes_[k].values[idx[k]];
        try {
          sc.set(as);
        } catch (const InputError& e) {
          throw InputError(std::string("--set-list: ") + e.what());
        }
        j.assignments.push_back(as);
        j.name += (k ? "," : "") + axes_[k].key + "=" + safe_name(axes_[k].values[idx[k]]);
      }
      j.scene_hash = sc.hash_of({""});
      j.dir = a_.out + "/" + j.name;
      j.log = a_.out + "/logs/" + j.name + ".log";
      jobs_.push_back(std::move(j));
      size_t k = axes_.size();
      while (k > 0 && ++idx[k - 1] == axes_[k - 1].values.size()) idx[--k] = 0;
      if (k == 0) break;
    }
    // Resume: an existing sweep in DIR must have run the same scene for each run name.
    const std::string manifest = a_.out + "/sweep.json";
    if (fs::exists(manifest)) {
      nlohmann::json m;
      try {
        std::ifstream f(manifest);
        m = nlohmann::json::parse(f);
      } catch (const std::exception&) {
        throw InputError(manifest + ": not a readable sweep manifest (remove it or use another --out)");
      }
      if (m.contains("runs") && m["runs"].is_array())
        for (const auto& r : m["runs"])
          for (auto& j : jobs_)
            if (r.value("name", "") == j.name && r.value("scene_hash", "") != j.scene_hash)
              throw InputError(j.dir + ": was run with other scene values (scene file or --set changed); use another --out");
      // Keep runs of earlier invocations (e.g. other values) in the manifest.
      if (m.contains("runs") && m["runs"].is_array())
        for (const auto& r : m["runs"]) {
          bool ours = false;
          for (const auto& j : jobs_) ours |= r.value("name", "") == j.name;
          if (!ours) earlier_runs_.push_back(r);
        }
    }
  }

  void write_manifest() {
    nlohmann::json m;
    m["scene"] = scene_path_;
    m["set"] = a_.sets;
    m["set_list"] = a_.set_lists;
    nlohmann::json runs = earlier_runs_;
    for (const auto& j : jobs_)
      runs.push_back({{"name", j.name}, {"dir", j.name}, {"set", j.assignments}, {"scene_hash", j.scene_hash},
                      {"status", j.status}, {"state_hash", j.state_hash}});
    m["runs"] = runs;
    write_file_atomic(a_.out + "/sweep.json", m.dump(2) + "\n");
  }

  std::vector<std::string> run_args(const Job& j, bool resume) const {
    std::vector<std::string> v = {"run", scene_path_};
    for (const auto& s : a_.sets) v.insert(v.end(), {"--set", s});
    for (const auto& s : j.assignments) v.insert(v.end(), {"--set", s});
    v.insert(v.end(), {"--threads", std::to_string(a_.threads), "--out", j.dir});
    if (resume) v.push_back("--resume");
    return v;
  }

  // Phase 1 (analyze = false): the runs; phase 2: `analyze` of every finished run.
  void run_phase(bool analyze) {
    std::vector<Job*> queue;
    for (auto& j : jobs_) {
      if (!analyze) {
        if (fs::exists(j.dir + "/summary.json")) {
          j.status = "done";
          j.state_hash = read_hash(j.dir + "/summary.json");
          say("sweep: %s: finished earlier, skipped", j.name.c_str());
          continue;
        }
        queue.push_back(&j);
      } else {
        if (j.status != "done") continue;
        if (newer_or_same(j.dir + "/analysis/summary.json", j.dir + "/summary.json")) continue;
        queue.push_back(&j);
      }
    }
    const size_t total = queue.size();
    size_t next = 0, finished = 0;
    std::map<pid_t, Job*> running;
    auto last_report = std::chrono::steady_clock::now();
    const char* what = analyze ? "analyze" : "run";
    while (next < queue.size() || !running.empty()) {
      if (StopSignals::requested() && !interrupted_) {
        interrupted_ = true;
        say("sweep: stopping: asking %zu running %s%s to checkpoint and stop", running.size(), what,
            running.size() == 1 ? "" : "s");
        for (auto& [pid, j] : running) ::kill(pid, SIGTERM);
      }
      while (!interrupted_ && next < queue.size() && running.size() < static_cast<size_t>(jobs_count_)) {
        Job& j = *queue[next++];
        const bool resume = !analyze && fs::exists(j.dir + "/checkpoint.bin");
        j.pid = spawn_self(analyze ? std::vector<std::string>{"analyze", j.dir} : run_args(j, resume), j.log);
        j.started = std::chrono::steady_clock::now();
        if (!analyze) j.status = "running";
        running[j.pid] = &j;
        say("sweep: [%zu/%zu] %s %s%s (log %s)", finished, total, analyze ? "analyzing" : "started", j.name.c_str(),
            resume ? " (resuming from its checkpoint)" : "", j.log.c_str());
      }
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid > 0 && running.count(pid)) {
        Job& j = *running[pid];
        running.erase(pid);
        ++finished;
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - j.started).count();
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        if (code == 0) {
          if (!analyze) {
            j.status = "done";
            j.state_hash = read_hash(j.dir + "/summary.json");
          }
          say("sweep: [%zu/%zu] %s %s in %.0f s%s%s", finished, total, j.name.c_str(),
              analyze ? "analyzed" : "finished", secs, j.state_hash.empty() || analyze ? "" : ", state hash ",
              analyze ? "" : j.state_hash.c_str());
        } else if (!analyze && (code == 3 || (interrupted_ && code == 128 + SIGTERM))) {
          // 3: stopped with a checkpoint; killed by our SIGTERM: stopped before its spreading
          // phase (bed), it starts over on the next invocation.
          j.status = "interrupted";
          say("sweep: [%zu/%zu] %s stopped%s", finished, total, j.name.c_str(),
              code == 3 ? " with a checkpoint" : " before its first checkpoint");
        } else {
          if (interrupted_ && analyze) continue;  // stopped by our SIGTERM: analysed on the next invocation
          j.status = "failed";
          say("sweep: [%zu/%zu] %s: %s failed (exit %d): %s", finished, total, j.name.c_str(), what, code,
              last_line(j.log).c_str());
        }
        if (!analyze) write_manifest();
        continue;
      }
      if (pid < 0 && errno == ECHILD) break;
      const auto now = std::chrono::steady_clock::now();
      if (!running.empty() && now - last_report > std::chrono::seconds(30)) {
        last_report = now;
        for (const auto& [p, j] : running)
          say("sweep:   %s: %s", j->name.c_str(), last_line(j->log).c_str());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  void cross_run() {
    std::vector<std::string> dirs;
    for (const auto& j : jobs_)
      if (j.status == "done" && fs::exists(j.dir + "/analysis/summary.json")) dirs.push_back(j.dir);
    if (dirs.empty()) {
      say("sweep: no analysed run; no cross-run analysis");
      return;
    }
    const auto summaries = analysis::read_run_summaries(dirs);
    const auto out = analysis::cross_run_analysis(summaries);
    for (const auto& w : out.warnings) say("spreadlab: %s", w.c_str());
    out.write(a_.out);
    say("sweep: cross-run analyses of %zu runs: %zu files -> %s", dirs.size(), out.files.size(), a_.out.c_str());
  }

  SweepArgs a_;
  std::string scene_path_;
  scene::Scene base_;
  std::vector<Axis> axes_;
  std::vector<Job> jobs_;
  nlohmann::json earlier_runs_ = nlohmann::json::array();
  int jobs_count_ = 1;
  bool interrupted_ = false;
};

void add_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "a run per value of one or more scene keys (in parallel), then the analyses of each and across runs");
  cmd->add_option("scene", a->scene, "scene file (TOML), e.g. assets/scenes/demo.toml")->required();
  cmd->add_option("--set-list", a->set_lists,
                  "swept key and its values, KEY=V1,V2,... (repeatable: the cartesian product), "
                  "e.g. blade.gap_over_D=1.5,2.0,2.5,3.0")
      ->required();
  cmd->add_option("--set", a->sets, "override a scene key in every run, KEY=VALUE (repeatable)");
  cmd->add_option("--jobs", a->jobs, "runs at a time (default: the number of cores / --threads-per-run)");
  cmd->add_option("--threads-per-run", a->threads, "OpenMP threads of each run")->capture_default_str();
  cmd->add_option("--out", a->out, "sweep directory: a run directory per value, logs/, the cross-run analyses")
      ->required();
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->callback([a]() { Sweep(*a).run(); });
}

const CommandRegistrar reg("sweep", &add_sweep);

}  // namespace
}  // namespace spreadlab::app
