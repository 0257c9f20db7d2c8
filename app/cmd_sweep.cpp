// spreadlab sweep SCENE.toml --set-list KEY=V1,V2,... [--set-list ...] [--set KEY=VALUE]...
//                 [--jobs N] [--threads-per-run T] [--scheduler local|slurm [slurm options]]
//                 [--no-wait] --out DIR
//           spreadlab sweep --collect DIR
// One run per value (several --set-list keys: their cartesian product): `run SCENE --set ...
// --threads T --out DIR/<key>=<value>` then `analyze` of it, as one task of a scheduler
// (engine/batch): child processes of this executable, N at a time (local, the default), or one
// task each of a Slurm job array (DIR must be on a file system the nodes share; DIR/slurm/
// holds the job scripts and Slurm's output; failed tasks are resubmitted once). Then the
// cross-run analyses (A3 fit, curves of all runs on one plot) into DIR/. With --no-wait the
// sweep submits and returns; `sweep --collect DIR` waits for the tasks (reading the sweep from
// DIR/sweep.json) and runs the cross-run analyses.
//   DIR/<key>=<value>[,<key2>=<value2>...]/  the run directories
//   DIR/logs/<run>.log                       each child's output (run, then analyze)
//   DIR/sweep.json                           the sweep: scene, sets, runs with status and state hash
//   DIR/sweep_summary.json, deposit_vs_gap.csv, fig*.png   the cross-run analyses
// Every scene value is checked before anything starts (bad input: exit 2, nothing written).
// Rerunning the same command resumes: runs with summary.json are skipped, runs with a
// checkpoint continue with --resume, analyses newer than their run are kept. A changed scene
// or --set for an existing run name is an error (use another --out). SIGINT/SIGTERM are passed
// to the running children (each writes a checkpoint); the sweep then exits with status 3 (Slurm:
// the sweep stops waiting and the tasks keep running; collect them later).
// Exit status 1 when a run failed (the others are still analysed), 0 when all succeeded.
#include <fcntl.h>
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
#include "app/scheduler_cli.h"
#include "engine/batch/scheduler.h"
#include "engine/util/stop_signals.h"
#include "engine/analysis/cross_run.h"
#include "engine/scene/scene.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"


namespace spreadlab::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string scene, out, collect;
  std::vector<std::string> set_lists, sets;
  int jobs = 0, threads = 1;
  bool quiet = false, no_wait = false;
  batch::SchedulerArgs sched;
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
  bool runs = false;                      // its task runs the simulation (else analyze only)
};


int default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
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
    if (!a_.collect.empty()) load_collect();
    prepare();  // every InputError happens here, before anything is written
    sched_ = batch::make_scheduler(a_.sched, jobs_count_, a_.out + "/slurm", a_.threads, "spreadlab-sweep");
    if (a_.no_wait && sched_->name() == "local") throw InputError("sweep: --no-wait needs --scheduler slurm");
    make_dirs(a_.out);
    make_dirs(a_.out + "/logs");
    write_manifest();
    if (sched_->name() == "local")
      say("sweep: %zu runs, %d at a time, %d thread%s each -> %s", jobs_.size(), jobs_count_, a_.threads,
          a_.threads == 1 ? "" : "s", a_.out.c_str());
    else
      say("sweep: %zu runs as a Slurm job array, %d thread%s each -> %s", jobs_.size(), a_.threads,
          a_.threads == 1 ? "" : "s", a_.out.c_str());
    const StopSignals stop_signals;

    const bool all_ended = run_tasks();
    write_manifest();
    if (!all_ended && !interrupted_) {
      say("sweep: submitted; `spreadlab sweep --collect %s` waits for the tasks and runs the cross-run analyses",
          a_.out.c_str());
      return 0;
    }
    if (interrupted_) {
      if (sched_->name() == "slurm")
        say("sweep: stopped waiting; the Slurm tasks keep running; `spreadlab sweep --collect %s` gathers them",
            a_.out.c_str());
      else
        say("sweep: interrupted; checkpoints written; rerun the same command to resume");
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

  // --collect DIR: the sweep as DIR/sweep.json recorded it, waiting for its tasks.
  void load_collect() {
    if (!a_.scene.empty() || !a_.set_lists.empty() || !a_.sets.empty())
      throw InputError("sweep --collect " + a_.collect + ": give only the sweep folder (the rest is in its sweep.json)");
    const std::string manifest = a_.collect + "/sweep.json";
    nlohmann::json m;
    try {
      std::ifstream f(manifest);
      if (!f) throw InputError(manifest + ": no sweep here (sweep.json missing)");
      m = nlohmann::json::parse(f);
      a_.scene = m.at("scene").get<std::string>();
      a_.sets = m.at("set").get<std::vector<std::string>>();
      a_.set_lists = m.at("set_list").get<std::vector<std::string>>();
      a_.threads = m.value("threads_per_run", 1);
      a_.jobs = m.value("jobs", 0);
      if (m.contains("scheduler")) {
        const auto& s = m["scheduler"];
        batch::SlurmOptions& so = a_.sched.slurm;
        a_.sched.scheduler = s.value("name", "local");
        so.partition = s.value("partition", "");
        so.time_limit = s.value("time", "");
        so.account = s.value("account", "");
        so.qos = s.value("qos", "");
        so.max_running = s.value("max_running", 0);
        so.retries = s.value("retries", 1);
        so.sbatch_args = s.value("sbatch_args", std::vector<std::string>{});
        so.poll_seconds = s.value("poll_seconds", 5.0);
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(manifest + ": not a readable sweep manifest: " + e.what());
    }
    a_.out = a_.collect;
    a_.no_wait = false;
    a_.sched.slurm.wait = true;
  }

  void prepare() {
    if (a_.scene.empty()) throw InputError("sweep: a scene file (or --collect DIR) is required");
    if (a_.out.empty()) throw InputError("sweep: --out DIR is required");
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
    m["threads_per_run"] = a_.threads;
    m["jobs"] = a_.jobs;
    const batch::SlurmOptions& so = a_.sched.slurm;
    m["scheduler"] = {{"name", a_.sched.scheduler}, {"partition", so.partition}, {"time", so.time_limit},
                      {"account", so.account}, {"qos", so.qos}, {"max_running", so.max_running},
                      {"retries", so.retries}, {"sbatch_args", so.sbatch_args}, {"poll_seconds", so.poll_seconds}};
    nlohmann::json runs = earlier_runs_;
    for (const auto& j : jobs_)
      runs.push_back({{"name", j.name}, {"dir", j.name}, {"set", j.assignments}, {"scene_hash", j.scene_hash},
                      {"status", j.status}, {"state_hash", j.state_hash}});
    m["runs"] = runs;
    write_file_atomic(a_.out + "/sweep.json", m.dump(2) + "\n");
  }

  std::vector<std::string> run_args(const Job& j) const {
    std::vector<std::string> v = {"run", scene_path_};
    for (const auto& s : a_.sets) v.insert(v.end(), {"--set", s});
    for (const auto& s : j.assignments) v.insert(v.end(), {"--set", s});
    v.insert(v.end(), {"--threads", std::to_string(a_.threads), "--out", fs::absolute(j.dir).string()});
    return v;
  }

  // One task per run that needs work: `run` (resuming from its checkpoint) then `analyze`, or
  // only `analyze` when the run finished earlier and its analyses are older than it.
  bool run_tasks() {
    std::vector<batch::Task> tasks;
    std::vector<Job*> owner;
    const std::string exe = batch::self_exe();
    for (auto& j : jobs_) {
      const bool finished = fs::exists(j.dir + "/summary.json");
      if (finished) {
        j.status = "done";
        j.state_hash = read_hash(j.dir + "/summary.json");
        say("sweep: %s: finished earlier, skipped", j.name.c_str());
        if (newer_or_same(j.dir + "/analysis/summary.json", j.dir + "/summary.json")) continue;
      }
      batch::Task t;
      t.name = j.name;
      t.log = fs::absolute(j.log).string();
      j.runs = !finished;
      if (j.runs) {
        std::vector<std::string> r = run_args(j);
        r.insert(r.begin(), exe);
        t.commands.push_back(r);
        t.resume_if_exists = fs::absolute(j.dir + "/checkpoint.bin").string();
      }
      t.commands.push_back({exe, "analyze", fs::absolute(j.dir).string()});
      tasks.push_back(std::move(t));
      owner.push_back(&j);
    }
    if (tasks.empty()) return true;
    const size_t total = tasks.size();
    size_t finished = 0;
    std::map<size_t, std::chrono::steady_clock::time_point> running;
    auto last_report = std::chrono::steady_clock::now();
    batch::Events ev;
    ev.started = [&](size_t i, size_t c) {
      Job& j = *owner[i];
      const bool analyze = !j.runs || c > 0;
      if (!analyze) j.status = "running";
      if (!running.count(i)) running[i] = std::chrono::steady_clock::now();
      const bool resume = !analyze && fs::exists(j.dir + "/checkpoint.bin");
      say("sweep: [%zu/%zu] %s %s%s (log %s)", finished, total, analyze ? "analyzing" : "started", j.name.c_str(),
          resume ? " (resuming from its checkpoint)" : "", j.log.c_str());
      if (!analyze) write_manifest();
    };
    ev.finished = [&](size_t i, const batch::TaskResult& r) {
      Job& j = *owner[i];
      running.erase(i);
      ++finished;
      const bool run_ok = fs::exists(j.dir + "/summary.json");
      if (run_ok) {
        j.status = "done";
        j.state_hash = read_hash(j.dir + "/summary.json");
      }
      const bool failed_in_run = r.code != 0 && j.runs && r.failed_command == 0;
      const std::string retried = r.attempts > 1 ? " (after " + std::to_string(r.attempts) + " submissions)" : "";
      if (r.code == 0) {
        say("sweep: [%zu/%zu] %s %s in %.0f s%s%s%s", finished, total, j.name.c_str(), j.runs ? "finished" : "analyzed",
            r.seconds, j.runs && !j.state_hash.empty() ? ", state hash " : "", j.runs ? j.state_hash.c_str() : "",
            retried.c_str());
      } else if (failed_in_run && (r.code == 3 || (interrupted_ && r.code == 128 + SIGTERM))) {
        // 3: stopped with a checkpoint; killed by our SIGTERM: stopped before its spreading
        // phase (bed), it starts over on the next invocation.
        j.status = "interrupted";
        say("sweep: [%zu/%zu] %s stopped%s", finished, total, j.name.c_str(),
            r.code == 3 ? " with a checkpoint" : " before its first checkpoint");
      } else if (!failed_in_run && interrupted_) {
        // the analysis was stopped by our SIGTERM: analysed on the next invocation
      } else {
        j.status = "failed";
        const std::string why = r.code < 0 ? "ended without a result (cancelled, time limit or node failure)"
                                           : "exit " + std::to_string(r.code);
        say("sweep: [%zu/%zu] %s: %s failed (%s)%s: %s%s%s", finished, total, j.name.c_str(),
            failed_in_run ? "run" : "analyze", why.c_str(), retried.c_str(), batch::last_line(j.log).c_str(),
            r.note.empty() ? "" : "; see also ", r.note.c_str());
      }
      write_manifest();
    };
    ev.tick = [&] {
      const auto now = std::chrono::steady_clock::now();
      if (running.empty() || now - last_report < std::chrono::seconds(30)) return;
      last_report = now;
      for (const auto& [i, t] : running) say("sweep:   %s: %s", owner[i]->name.c_str(), batch::last_line(owner[i]->log).c_str());
    };
    ev.stop = [&] {
      if (StopSignals::requested() && !interrupted_) {
        interrupted_ = true;
        if (sched_->name() == "local")
          say("sweep: stopping: asking %zu running task%s to checkpoint and stop", running.size(),
              running.size() == 1 ? "" : "s");
      }
      return interrupted_ ? 2 : 0;
    };
    const bool all = sched_->run(tasks, ev);
    if (!all)
      for (auto* j : owner)
        if (j->status == "pending" || j->status == "running") j->status = sched_->name() == "slurm" ? "submitted" : j->status;
    return all;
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
  std::unique_ptr<batch::Scheduler> sched_;
};

void add_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "a run per value of one or more scene keys (in parallel), then the analyses of each and across runs");
  cmd->add_option("scene", a->scene, "scene file (TOML), e.g. assets/scenes/demo.toml");
  cmd->add_option("--set-list", a->set_lists,
                  "swept key and its values, KEY=V1,V2,... (repeatable: the cartesian product), "
                  "e.g. blade.gap_over_D=1.5,2.0,2.5,3.0");
  cmd->add_option("--set", a->sets, "override a scene key in every run, KEY=VALUE (repeatable)");
  cmd->add_option("--jobs", a->jobs, "runs at a time (default: the number of cores / --threads-per-run)");
  cmd->add_option("--threads-per-run", a->threads, "OpenMP threads of each run")->capture_default_str();
  cmd->add_option("--out", a->out, "sweep directory: a run directory per value, logs/, the cross-run analyses");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  add_scheduler_options(cmd, a->sched);
  cmd->add_flag("--no-wait", a->no_wait, "slurm: submit the job array and return (then `sweep --collect DIR`)");
  cmd->add_option("--collect", a->collect,
                  "wait for the tasks of the sweep in DIR (as its sweep.json recorded it), resubmit failed "
                  "ones once, then run the cross-run analyses");
  cmd->callback([a]() {
    SweepArgs args = *a;
    args.sched.slurm.wait = !args.no_wait;
    Sweep(args).run();
  });
}

const CommandRegistrar reg("sweep", &add_sweep);

}  // namespace
}  // namespace spreadlab::app
