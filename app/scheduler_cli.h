// The scheduler options shared by `sweep` and `gap` (engine/batch/scheduler.h): --scheduler
// local|slurm and the Slurm submission options.
#pragma once
#include <CLI/CLI.hpp>

#include "engine/batch/scheduler.h"

namespace spreadlab::app {

inline void add_scheduler_options(CLI::App* c, batch::SchedulerArgs& a) {
  c->add_option("--scheduler", a.scheduler,
                "where the runs go: local (child processes here, the default) or slurm (a job array, "
                "one run per task; the output folder must be on a file system the nodes share)")
      ->check(CLI::IsMember({"local", "slurm"}));
  c->add_option("--partition", a.slurm.partition, "slurm: the partition (default: the cluster's)");
  c->add_option("--time", a.slurm.time_limit, "slurm: time limit of each task (sbatch --time), e.g. 2:00:00");
  c->add_option("--account", a.slurm.account, "slurm: the account to charge");
  c->add_option("--qos", a.slurm.qos, "slurm: the quality of service");
  c->add_option("--max-running", a.slurm.max_running, "slurm: at most N tasks of the array at a time (--array=...%N)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--retries", a.slurm.retries, "slurm: resubmissions of a failed task (default 1)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--sbatch-arg", a.slurm.sbatch_args, "slurm: an extra sbatch option, e.g. --sbatch-arg=--mem=4G (repeatable)")
      ->allow_extra_args(false);
  c->add_option("--poll", a.slurm.poll_seconds, "slurm: seconds between looks at the queue (default 5)")
      ->check(CLI::PositiveNumber);
}

}  // namespace spreadlab::app
