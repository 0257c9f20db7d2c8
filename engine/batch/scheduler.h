// Schedulers: where the many simulations of a sweep or a gap diagnosis run. One abstraction,
// two engines:
//   LocalScheduler - child processes on this machine, N at a time (the default);
//   SlurmScheduler - a Slurm job array (`sbatch --array`), one task per Task, on a shared
//                    file system; waits for the array, resubmits failed tasks once.
// A Task is a short list of commands (full argv, e.g. {exe, "run", ...} then {exe, "analyze",
// DIR}) run one after the other, stopping at the first that fails; their stdout and stderr go
// to the task's log. The caller hears about each task through Events, always on its own thread.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace spreadlab::batch {

struct Task {
  std::string name;                              // unique within a batch; used in file names
  std::vector<std::vector<std::string>> commands;
  std::string log;                               // stdout + stderr of every command
  bool append_log = true;                        // false: truncate the log when the task starts
  // When this file exists as the task starts, "--resume" is appended to its first command
  // (a run stopped with a checkpoint, e.g. by a Slurm time limit, continues on resubmission).
  std::string resume_if_exists;
};

struct TaskResult {
  int code = 0;               // exit status of the failing command (0: all succeeded);
                              // 128+N: killed by signal N; -1: ended without a result
  size_t failed_command = 0;  // index of the failing command (when code != 0)
  double seconds = 0;         // wall time of the task
  int attempts = 1;           // submissions it took (Slurm resubmits a failed task once)
  std::string note;           // where to look when it failed (a Slurm output file)
};

struct Events {
  std::function<void(size_t task, size_t command)> started;        // a command started
  std::function<void(size_t task, const TaskResult&)> finished;    // a task ended
  std::function<void()> tick;                                      // about every poll
  // 0: go on; 1: start nothing more (running tasks finish); 2: also stop the running ones
  // (local: SIGTERM, each run writes a checkpoint; Slurm: stop waiting, the jobs keep running).
  std::function<int()> stop;
};

class Scheduler {
 public:
  virtual ~Scheduler() = default;
  virtual std::string name() const = 0;
  // How many tasks run at once here (for messages); 0 = up to the cluster.
  virtual int slots() const = 0;
  // Runs every task. Returns true when all of them ended (finished was called for each);
  // false when it returned early: stopped, or (Slurm without waiting) submitted only.
  virtual bool run(const std::vector<Task>& tasks, const Events& ev) = 0;
};

class LocalScheduler : public Scheduler {
 public:
  explicit LocalScheduler(int jobs) : jobs_(jobs < 1 ? 1 : jobs) {}
  std::string name() const override { return "local"; }
  int slots() const override { return jobs_; }
  bool run(const std::vector<Task>& tasks, const Events& ev) override;

 private:
  int jobs_;
};

struct SlurmOptions {
  std::string work_dir;       // job scripts, task results, Slurm output (on the shared file system)
  std::string job_name = "spreadlab";
  std::string partition, time_limit, account, qos;  // "" = the cluster's default
  int cpus_per_task = 1;
  int max_running = 0;        // array throttle (--array=...%N); 0 = no limit
  std::vector<std::string> sbatch_args;  // passed to sbatch as they are
  bool wait = true;           // false: submit and return (collect later)
  int retries = 1;            // resubmissions of a failed task
  double poll_seconds = 5;
  std::string sbatch = "sbatch", squeue = "squeue", scancel = "scancel";  // the Slurm commands
};

class SlurmScheduler : public Scheduler {
 public:
  explicit SlurmScheduler(SlurmOptions o);
  std::string name() const override { return "slurm"; }
  int slots() const override { return opt_.max_running; }
  bool run(const std::vector<Task>& tasks, const Events& ev) override;
  const SlurmOptions& options() const { return opt_; }

 private:
  SlurmOptions opt_;
};

// The scheduler options of a command line (sweep, gap), and the scheduler they make.
struct SchedulerArgs {
  std::string scheduler = "local";  // local | slurm
  SlurmOptions slurm;
};
// InputError for an unknown scheduler or a bad option; `jobs` is the local parallelism,
// `work_dir` the Slurm folder, `threads` the threads of each run (the Slurm task's CPUs).
std::unique_ptr<Scheduler> make_scheduler(const SchedulerArgs& a, int jobs, const std::string& work_dir,
                                          int threads, const std::string& job_name);

// The running executable's absolute path (/proc/self/exe).
std::string self_exe();
// s quoted for a POSIX shell.
std::string shell_quote(const std::string& s);
// The last line of a text file ("" if unreadable), for progress and failure messages.
std::string last_line(const std::string& path);

}  // namespace spreadlab::batch
