// What every training run writes, shared by all algorithms (DQN, TD3, TRPO, GAIL, BC, GAIRL):
//   DIR/summary.json   algo, env, seed, env_steps, updates, wall_s, eval {episodes, mean, std},
//                      the resolved config, plus algorithm extras
//   DIR/config.toml    the resolved configuration (what --resume reads back)
//   DIR/monitor.csv    Stable-Baselines3 Monitor format: '#{"t_start": …, "env_id": …}', then
//                      'r,l,t', one row per training episode
//   DIR/progress.csv   periodic rows (env steps, updates, steps/s, eval mean/std, losses …)
// and the one-line progress display on stderr. Default folder:
// runs/{env}__{algo}__{seed}__{YYYYmmdd-HHMMSS}.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/rl/evaluate.h"

namespace gairl {

// "runs/CartPole-v1__dqn__0__20240131-235959" (local time).
std::filesystem::path default_run_dir(const std::string& env_id, const std::string& algo,
                                      uint64_t seed, std::time_t when = std::time(nullptr));
// Creates `dir` (and parents); IoError naming it when that fails.
void ensure_dir(const std::filesystem::path& dir);

// An exclusive hold on a run folder for as long as the object lives (an flock on DIR/run.lock,
// released by the kernel when the process dies), so that two processes — two sweeps, a sweep and
// a hand-started run — never train the same folder at once. Creates DIR. IoError naming the
// folder when another process holds it, or when the lock file cannot be made.
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::filesystem::path& dir);
  ~RunFolderLock();
  // For a command that failed before writing anything: when the folder holds nothing but the
  // lock file, releases the lock, removes the lock file and, if the lock made the folder, the
  // folder. Otherwise (something was written) it keeps everything.
  void release_if_unused();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  std::filesystem::path dir_;
  bool made_dir_ = false;
  int fd_ = -1;
};

// summary.json. `extra` entries are merged in at the top level.
struct RunSummary {
  std::string algo;
  std::string env;
  uint64_t seed = 0;
  int64_t env_steps = 0;
  int64_t updates = 0;   // gradient steps (or policy iterations, for TRPO)
  int64_t episodes = 0;  // training episodes finished
  double wall_s = 0;     // training wall time, summed over resumed segments
  EvalResult eval;       // final evaluation with the true reward
  nlohmann::json config = nlohmann::json::object();  // the resolved settings
  nlohmann::json extra = nlohmann::json::object();

  nlohmann::json to_json() const;
};
// Writes DIR/summary.json atomically.
void write_summary(const std::filesystem::path& dir, const RunSummary& s);

// monitor.csv as SB3's Monitor writes it (r and t rounded to 6 decimals, t in seconds since
// t_start, Unix time).
class MonitorCsv {
 public:
  // A new file (replacing any old one); t_start = now.
  MonitorCsv(const std::filesystem::path& file, const std::string& env_id);
  // Continues a file after a resume: truncates it to `bytes` (its size at the checkpoint) and
  // keeps the original t_start. IoError when the file is shorter than that.
  static MonitorCsv resume(const std::filesystem::path& file, uint64_t bytes, double t_start);

  void add(double episode_return, int64_t length);
  uint64_t bytes() const { return bytes_; }
  double t_start() const { return t_start_; }

 private:
  MonitorCsv() = default;
  std::filesystem::path file_;
  double t_start_ = 0;
  uint64_t bytes_ = 0;
};

// progress.csv: a header of column names, then rows; NaN values are written as empty cells.
class ProgressCsv {
 public:
  ProgressCsv(const std::filesystem::path& file, std::vector<std::string> columns);
  static ProgressCsv resume(const std::filesystem::path& file, std::vector<std::string> columns,
                            uint64_t bytes);
  // ShapeError unless values has one entry per column.
  void add(const std::vector<double>& values);
  uint64_t bytes() const { return bytes_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  ProgressCsv() = default;
  std::filesystem::path file_;
  std::vector<std::string> columns_;
  uint64_t bytes_ = 0;
};

// The one-line display "steps 12,288/50,000 (25%)  2,310 steps/s  return 187.3  ETA 0:16",
// redrawn in place on a terminal at most every `min_interval_s` (on a pipe, one line every
// 10 s), so it never slows training.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled, double min_interval_s = 0.25);
  // Redraws if enough time has passed (or `force`). `recent_return` NaN: not shown. `note` is
  // appended (e.g. "eval 475.2 ± 3.1").
  void update(int64_t steps, int64_t total, double recent_return, const std::string& note = "",
              bool force = false);
  // Ends the line (a newline on a terminal).
  void finish();
  // Steps per second since construction (or since the last reset_rate).
  double steps_per_second(int64_t steps) const;
  void reset_rate(int64_t steps);

 private:
  bool enabled_, tty_;
  double min_interval_;
  std::chrono::steady_clock::time_point start_, last_;
  int64_t start_steps_ = 0;
  bool drawn_ = false;
};

// Wall-clock seconds since an origin (steady clock).
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Unix time in seconds (what SB3's Monitor writes as t_start).
double unix_time();

}  // namespace gairl
