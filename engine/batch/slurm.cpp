// SlurmScheduler: the tasks as one Slurm job array on a shared file system.
//   WORK/tasks/<key>.sh     one bash script per task: its commands in order, output to the
//                           task's log, then WORK/rc/<key>.rc = "code failed_command seconds"
//                           (written atomically; a task killed hard leaves none)
//   WORK/array.sh           the array's batch script: line SLURM_ARRAY_TASK_ID+1 of the list
//                           file (its argument) names the task script to run
//   WORK/submit-<n>.list    the task keys of submission n, in array-index order
//   WORK/out/%A_%a.out      Slurm's own output of each array task
//   WORK/state.json         per task key: job id, array index and submissions so far, so that
//                           a later invocation (`sweep --collect`, a rerun) waits for tasks
//                           still queued instead of submitting them twice.
// Waiting polls the rc files and `squeue --me -r` every few seconds; a task that is neither
// queued nor has an rc file (cancelled, time limit, node failure) counts as failed (-1) after
// two polls. Failed tasks are resubmitted `retries` times (a run stopped by the time limit has
// written a checkpoint and resumes). Arrays hold at most 1000 tasks (Slurm's default
// MaxArraySize is 1001); more tasks are split into several arrays.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "engine/batch/scheduler.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::batch {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxArray = 1000;

// Runs a shell command line; returns its exit status and its stdout + stderr.
int capture(const std::string& cmd, std::string& out) {
  out.clear();
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

// A file-name-safe key of a task name.
std::string key_of(const std::string& name) {
  std::string k;
  for (char c : name) k.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '=' || c == ',' ? c : '_');
  return k.empty() ? "task" : k;
}

std::string task_script(const Task& t, const std::string& rc_file) {
  std::string s = "#!/bin/bash\n# spreadlab task " + t.name + " (written by the Slurm scheduler)\n";
  s += "rcfile=" + shell_quote(rc_file) + "\nstart=$(date +%s)\n";
  s += "finish() { printf '%s %s %s\\n' \"$1\" \"$2\" \"$(( $(date +%s) - start ))\" > \"$rcfile.tmp.$$\" && mv -f \"$rcfile.tmp.$$\" \"$rcfile\"; exit \"$1\"; }\n";
  // SIGTERM (time limit, scancel): the running command gets it too and writes a checkpoint;
  // the script records its exit status instead of dying first.
  s += "trap 'echo \"spreadlab task: SIGTERM (time limit or scancel)\"' TERM\n";
  s += std::string("exec ") + (t.append_log ? ">>" : ">") + shell_quote(t.log) + " 2>&1\n";
  s += "echo \"spreadlab task " + t.name + ": job ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID:-?} on $(hostname)\"\n";
  s += "resume=()\n";
  if (!t.resume_if_exists.empty())
    s += "[ -e " + shell_quote(t.resume_if_exists) + " ] && resume=(--resume)\n";
  for (size_t c = 0; c < t.commands.size(); ++c) {
    std::string line;
    for (const auto& a : t.commands[c]) {  // appends, not "a" + b: GCC 12's -Wrestrict false positive
      if (!line.empty()) line += ' ';
      line += shell_quote(a);
    }
    if (c == 0) line += " \"${resume[@]}\"";
    s += line + " </dev/null || finish $? " + std::to_string(c) + "\n";
  }
  s += "finish 0 0\n";
  return s;
}

struct TaskState {
  std::string job;   // array job id of the last submission ("" = never submitted)
  size_t index = 0;  // array index in that submission
  int attempts = 0;  // submissions during this invocation
  int missing = 0;   // polls on which it was neither queued nor finished
  bool announced = false, done = false;
};

}  // namespace

SlurmScheduler::SlurmScheduler(SlurmOptions o) : opt_(std::move(o)) {
  if (opt_.work_dir.empty()) throw InputError("slurm: no work folder for the job scripts");
  if (opt_.cpus_per_task < 1) throw InputError("--cpus-per-task must be >= 1");
  if (opt_.max_running < 0) throw InputError("--max-running must be >= 0");
  if (opt_.retries < 0) throw InputError("--retries must be >= 0");
}

bool SlurmScheduler::run(const std::vector<Task>& tasks, const Events& ev) {
  const std::string work = fs::absolute(opt_.work_dir).string();
  make_dirs(work + "/tasks");
  make_dirs(work + "/rc");
  make_dirs(work + "/out");
  write_file_atomic(work + "/array.sh",
                    "#!/bin/bash\n# spreadlab job array: line SLURM_ARRAY_TASK_ID+1 of the list file ($1) names the task\n"
                    "key=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$1\")\n"
                    "exec bash " + shell_quote(work + "/tasks") + "/\"$key.sh\"\n");
  std::vector<std::string> keys(tasks.size());
  std::set<std::string> seen;
  for (size_t i = 0; i < tasks.size(); ++i) {
    keys[i] = key_of(tasks[i].name);
    if (!seen.insert(keys[i]).second) throw std::runtime_error("slurm: two tasks named " + keys[i]);
    write_file_atomic(work + "/tasks/" + keys[i] + ".sh", task_script(tasks[i], work + "/rc/" + keys[i] + ".rc"));
  }
  auto rc_path = [&](size_t i) { return work + "/rc/" + keys[i] + ".rc"; };

  // What earlier invocations submitted.
  nlohmann::json saved = nlohmann::json::object();
  const std::string state_path = work + "/state.json";
  if (fs::exists(state_path)) {
    try {
      std::ifstream f(state_path);
      saved = nlohmann::json::parse(f);
    } catch (const std::exception&) {
      saved = nlohmann::json::object();
    }
  }
  std::vector<TaskState> st(tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i)
    if (saved.contains(keys[i])) {
      st[i].job = saved[keys[i]].value("job", "");
      st[i].index = saved[keys[i]].value("index", size_t{0});
    }
  auto save_state = [&] {
    for (size_t i = 0; i < tasks.size(); ++i)
      if (!st[i].job.empty()) saved[keys[i]] = {{"job", st[i].job}, {"index", st[i].index}};
    write_file_atomic(state_path, saved.dump(1) + "\n");
  };

  // The queue: (array job id, index) -> state letter (PD, R, CG...). false when squeue failed.
  std::string me;
  if (const char* u = std::getenv("USER")) me = u;
  auto query = [&](std::map<std::pair<std::string, size_t>, std::string>& q, std::string& err) {
    q.clear();
    std::string out;
    const int rc = capture(shell_quote(opt_.squeue) + " -h -r --me -o '%F %K %t'", out);
    if (rc != 0) {
      err = trim(out);
      return false;
    }
    std::istringstream in(out);
    std::string job, idx, state;
    while (in >> job >> idx >> state) {
      try {
        q[{job, static_cast<size_t>(std::stoul(idx))}] = state;
      } catch (const std::exception&) {  // "N/A": not an array task
      }
    }
    return true;
  };

  auto submit = [&](const std::vector<size_t>& which) {
    for (size_t from = 0; from < which.size(); from += kMaxArray) {
      const size_t n = std::min(kMaxArray, which.size() - from);
      std::string list;
      for (size_t k = 0; k < n; ++k) list += keys[which[from + k]] + "\n";
      int serial = 0;
      std::string list_path;
      do list_path = work + "/submit-" + std::to_string(++serial) + ".list";
      while (fs::exists(list_path));
      write_file_atomic(list_path, list);
      std::string cmd = shell_quote(opt_.sbatch) + " --parsable --array=0-" + std::to_string(n - 1);
      if (opt_.max_running > 0) cmd += "%" + std::to_string(opt_.max_running);
      cmd += " --job-name=" + shell_quote(opt_.job_name) + " --cpus-per-task=" + std::to_string(opt_.cpus_per_task);
      cmd += " --output=" + shell_quote(work + "/out/%A_%a.out") + " --chdir=" + shell_quote(fs::current_path().string());
      // appends, not " x" + y: GCC 12 warns -Wrestrict (a false positive) on that form
      auto arg = [&cmd](const char* flag, const std::string& v) {
        cmd += flag;
        cmd += shell_quote(v);
      };
      if (!opt_.partition.empty()) arg(" --partition=", opt_.partition);
      if (!opt_.time_limit.empty()) arg(" --time=", opt_.time_limit);
      if (!opt_.account.empty()) arg(" --account=", opt_.account);
      if (!opt_.qos.empty()) arg(" --qos=", opt_.qos);
      for (const auto& a : opt_.sbatch_args) arg(" ", a);
      cmd += ' ';
      cmd += shell_quote(work + "/array.sh");
      cmd += ' ';
      cmd += shell_quote(list_path);
      std::string out;
      const int rc = capture(cmd, out);
      out = trim(out);
      const std::string job = out.substr(0, out.find(';'));
      if (rc != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
        throw std::runtime_error("slurm: sbatch failed (exit " + std::to_string(rc) + "): " +
                                 (out.empty() ? "no output" : out.substr(out.rfind('\n') + 1)) + " [" + cmd + "]");
      for (size_t k = 0; k < n; ++k) {
        TaskState& s = st[which[from + k]];
        s.job = job;
        s.index = k;
        ++s.attempts;
        s.missing = 0;
        s.announced = false;
      }
      std::fprintf(stderr, "slurm: submitted job array %s (%zu task%s)\n", job.c_str(), n, n == 1 ? "" : "s");
    }
    save_state();
  };

  // Tasks still queued from an earlier invocation are waited for; the others are submitted.
  std::map<std::pair<std::string, size_t>, std::string> q;
  std::string qerr;
  if (!query(q, qerr)) throw std::runtime_error("slurm: squeue failed: " + qerr);
  std::vector<size_t> fresh;
  size_t adopted = 0;
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (!st[i].job.empty() && q.count({st[i].job, st[i].index})) {
      st[i].attempts = 1;
      ++adopted;
      continue;
    }
    if (!st[i].job.empty() && fs::exists(rc_path(i))) {  // ended since the last invocation looked
      st[i].attempts = 1;
      continue;
    }
    std::error_code ec;
    fs::remove(rc_path(i), ec);
    fresh.push_back(i);
  }
  if (adopted) std::fprintf(stderr, "slurm: %zu task%s still queued from before; waiting for them\n", adopted, adopted == 1 ? "" : "s");
  if (!fresh.empty()) submit(fresh);
  if (!opt_.wait) return false;

  size_t ended = 0;
  auto last_poll = std::chrono::steady_clock::now() - std::chrono::hours(1);
  auto squeue_ok_at = std::chrono::steady_clock::now();
  const auto poll = std::chrono::duration<double>(opt_.poll_seconds);
  while (ended < tasks.size()) {
    if (ev.stop && ev.stop() > 0) {
      save_state();
      std::fprintf(stderr, "slurm: stopped waiting; %zu task%s keep running in the queue\n", tasks.size() - ended,
                   tasks.size() - ended == 1 ? "" : "s");
      return false;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll < poll) {
      if (ev.tick) ev.tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    last_poll = now;
    const bool have_queue = query(q, qerr);
    if (have_queue) {
      squeue_ok_at = now;
    } else if (now - squeue_ok_at > std::chrono::minutes(10)) {
      save_state();
      throw std::runtime_error("slurm: squeue has failed for 10 minutes: " + qerr +
                               " (the tasks may still run; collect them later)");
    }
    std::vector<size_t> again;
    for (size_t i = 0; i < tasks.size(); ++i) {
      TaskState& s = st[i];
      if (s.done) continue;
      TaskResult res;
      bool over = false;
      std::ifstream rf(rc_path(i));
      long code = 0, cmd = 0;
      double secs = 0;
      if (rf >> code >> cmd >> secs) {
        over = true;
        res.code = static_cast<int>(code);
        res.failed_command = static_cast<size_t>(cmd);
        res.seconds = secs;
      } else if (have_queue) {
        const auto it = q.find({s.job, s.index});
        if (it != q.end()) {
          s.missing = 0;
          if (!s.announced && it->second == "R") {
            s.announced = true;
            if (ev.started) ev.started(i, 0);
          }
        } else if (++s.missing >= 2) {  // left the queue without a result
          over = true;
          res.code = -1;
        }
      }
      if (!over) continue;
      res.attempts = s.attempts;
      res.note = work + "/out/" + s.job + "_" + std::to_string(s.index) + ".out";
      if (res.code != 0 && s.attempts <= opt_.retries) {
        std::fprintf(stderr, "slurm: %s failed (%s); resubmitting\n", tasks[i].name.c_str(),
                     res.code < 0 ? "ended without a result" : ("exit " + std::to_string(res.code)).c_str());
        std::error_code ec;
        fs::remove(rc_path(i), ec);
        again.push_back(i);
        continue;
      }
      s.done = true;
      ++ended;
      if (ev.finished) ev.finished(i, res);
    }
    if (!again.empty()) submit(again);
    if (ev.tick) ev.tick();
  }
  return true;
}

std::unique_ptr<Scheduler> make_scheduler(const SchedulerArgs& a, int jobs, const std::string& work_dir, int threads,
                                          const std::string& job_name) {
  if (a.scheduler == "local") return std::make_unique<LocalScheduler>(jobs);
  if (a.scheduler != "slurm") throw InputError("--scheduler: unknown scheduler '" + a.scheduler + "' (known: local, slurm)");
  SlurmOptions o = a.slurm;
  o.work_dir = work_dir;
  o.cpus_per_task = threads;
  if (o.job_name.empty() || o.job_name == "spreadlab") o.job_name = job_name;
  return std::make_unique<SlurmScheduler>(o);
}

}  // namespace spreadlab::batch
