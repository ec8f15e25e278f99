// Running a sweep's grid on this machine: P worker processes, each a `gairl run --jobs T` in its
// own run folder, P · T within the cores (plan_sweep_cores); finished runs are skipped, killed or failed ones are continued (`gairl run --resume`:
// the agents they finished are kept), a failing run is reported and the others go on; progress and
// an ETA after every change and every `progress_every_s`.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "gairl/experiment/sweep_config.h"

namespace gairl {

// How a sweep shares the cores between processes and threads: `processes` runs at a time, each
// `gairl run --jobs threads` (its agents on that many threads after Part 1).
struct SweepCorePlan {
  int cores = 1;      // the budget
  int processes = 1;  // runs at a time
  int threads = 1;    // each run's --jobs
};

// The plan for `processes` runs at a time (>= 1) with `threads` each (0: max(1, cores /
// processes)) on `cores` (0: `available`, the cores this process may use). ConfigError naming the
// options when the budget is more than `available` or processes · threads more than the budget,
// unless `oversubscribe`.
SweepCorePlan plan_sweep_cores(int available, int cores, int processes, int threads,
                               bool oversubscribe);

// "2 runs at a time × 4 threads each on 8 cores".
std::string describe_core_plan(const SweepCorePlan& plan);

struct SweepRunOptions {
  // The program and leading arguments; the run's args(plan.threads) follow. Default: this
  // executable.
  std::vector<std::string> program;
  SweepCorePlan plan;            // worker processes at a time and each one's threads
  double progress_every_s = 30;  // a progress line at least this often while runs go on
  double poll_s = 0.1;           // how often the workers' exits are collected
  std::function<void(const std::string&)> log;  // progress sink (default: stderr)
  // With every progress line: runs ended so far (skipped, done and failed) and the grid's runs.
  std::function<void(int ended, int total)> progress;
  // Asked every poll_s (gairl.sweep from Python: Ctrl-C or its progress callback raised): when
  // it returns true, no further run starts and the running ones get SIGTERM and are waited for;
  // their folders are left unfinished, so the next sweep continues them (--resume).
  std::function<bool()> stop_requested;
};

// kNotStarted: stop_requested ended the sweep before this run started.
enum class RunOutcome { kSkipped, kDone, kFailed, kConflict, kNotStarted };

struct RunReport {
  std::string name;
  RunOutcome outcome = RunOutcome::kFailed;
  std::string detail;    // "exit 2", "killed by signal 9", the conflict, …
  double wall_s = 0;     // of this attempt (0 when skipped)
  bool resumed = false;  // the folder held an unfinished run, continued with --resume
};

struct SweepRunResult {
  std::vector<RunReport> runs;  // in grid order
  int skipped = 0, done = 0, failed = 0;
  bool interrupted = false;  // stop_requested ended it; runs it stopped are kFailed, "interrupted"
};

// True when `dir` holds a finished run: summary.json parses and has an "agents" object.
bool run_finished(const std::filesystem::path& dir);

// Runs every run of the grid that has not finished; writes <out>/sweep-<name>.json and each
// run's run.json (its arguments) and run.log (its stdout and stderr). A finished folder whose
// run.json lists other arguments is a conflict: reported, left alone.
SweepRunResult run_sweep(const SweepGrid& grid, const SweepRunOptions& options);

// The path of the running executable (/proc/self/exe).
std::filesystem::path self_executable();

// Seconds until a sweep's runs are done, or -1 while unknown (no run finished from scratch yet).
// Each queued run is taken to cost the mean time of the runs this sweep finished from scratch
// (`fresh_walls`; a resumed run did only part of its work), raised to the longest time a running
// run has taken so far (an estimate the runs already exceed is too low, and the ETA would stand
// still); a running run needs that estimate minus its time so far; the work is shared by `jobs`
// workers.
double sweep_eta_s(const std::vector<double>& fresh_walls,
                   const std::vector<double>& running_elapsed, size_t queued, int jobs);

// "1h02m", "4m12s", "9s".
std::string format_duration(double seconds);

}  // namespace gairl
