// `gairl train --algo trpo`: TRPO on the true reward from a configuration file (or the defaults)
// and command-line values to a run folder — monitor.csv, progress.csv (one row per policy
// update), the final policy (policy/) and the best evaluated one (best_policy/), config.toml and
// summary.json — and the recorder that GAIL's trainer shares.
//
// Configuration file (every key optional; unknown keys are errors naming the key):
//   algo = "trpo"           # must match --algo when given
//   env = "CartPole-v1"
//   seed = 0
//   total_steps = 1000000   # --steps overrides
//   [trpo]  TrpoConfig (rl/trpo.h), with [trpo.policy] and [trpo.value]
//   [eval]  OnPolicyEvalConfig below
// --resume is not supported (a TRPO run is short; it refuses with a message).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/settings.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/run_output.h"
#include "gairl/rl/trainers.h"
#include "gairl/rl/trpo.h"

namespace gairl {

struct SettingsContext;

struct OnPolicyEvalConfig {
  int64_t eval_freq = 10'240;     // env steps between evaluations with the true reward (checked
                                  // after each policy update); 0: final only
  int eval_episodes = 10;         // episodes per evaluation (deterministic policy)
  int64_t eval_seed = 1'000'000;  // seed of the first evaluation episode (episode i: eval_seed + i)
  int recent_episodes = 100;      // window of rollout/ep_rew_mean (SB3's stats_window_size)
  double progress_interval = 0.25;  // seconds between redraws of the progress line

  template <class V>
  void visit(V& v) {
    v("eval_freq", eval_freq, limits::kStepsOrZero);
    v("eval_episodes", eval_episodes, limits::kEpisodes);
    v("eval_seed", eval_seed, limits::kSeed);
    v("recent_episodes", recent_episodes, limits::kEpisodes);
    v("progress_interval", progress_interval);
  }
  void validate(const SettingsContext& c) const;
};

struct TrpoRunConfig {
  std::string algo = "trpo";
  std::string env = "";             // task id (--env overrides); required somewhere
  int64_t seed = 0;                 // the run's seed (--seed overrides)
  int64_t total_steps = 1'000'000;  // env steps (--steps overrides; paper: 1M low-dim tasks)
  TrpoConfig trpo;
  OnPolicyEvalConfig eval;

  template <class V>
  void visit(V& v) {
    v("algo", algo);
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("total_steps", total_steps, limits::kSteps);
    v("trpo", trpo);
    v("eval", eval);
  }
  void validate(const SettingsContext& c) const;
};

// Writes what a TRPO-generator run leaves behind while it trains: monitor.csv rows for every
// finished training episode, evaluations with the true reward when due, one progress.csv row per
// record() call, the progress line, best_policy/ at every new best evaluation.
class OnPolicyRecorder {
 public:
  // `columns` are the algorithm's own progress columns, after the common ones.
  OnPolicyRecorder(std::filesystem::path dir, std::string algo, const std::string& env_id,
                   const OnPolicyEvalConfig& config, bool progress, int64_t total_steps,
                   std::vector<std::string> columns);

  // After a policy update (TRPO) or a round (GAIL); `values` match the columns given above.
  void record(const Trpo& trpo, const TrpoUpdateStats& st, const std::vector<double>& values);
  // Evaluates unless the last evaluation was at this step, saves policy/ and ends the line.
  const EvalResult& finish(const Trpo& trpo);

  // Mean true return of the last `recent_episodes` training episodes (NaN before the first).
  double recent_return(const Trpo& trpo) const;
  const nlohmann::json& evaluations() const { return evaluations_; }
  const EvalResult& last_eval() const { return last_eval_; }
  double wall_s() const { return clock_.seconds(); }
  double eval_wall_s() const { return eval_s_; }  // of which evaluating

 private:
  void evaluate(const Trpo& trpo);

  std::filesystem::path dir_;
  std::string algo_;
  OnPolicyEvalConfig config_;
  int64_t total_steps_;
  std::unique_ptr<Env> eval_env_;
  MonitorCsv monitor_;
  ProgressCsv progress_;
  ProgressLine line_;
  Stopwatch clock_;
  size_t episodes_logged_ = 0;
  int64_t next_eval_ = 0;
  int64_t last_eval_step_ = -1;
  double eval_s_ = 0;
  double best_mean_ = 0;
  EvalResult last_eval_;
  nlohmann::json evaluations_ = nlohmann::json::array();
  std::string note_;
};

// Mean true return of the policy's evaluation action (argmax / mean) on `env`.
EvalResult evaluate_stochastic(const StochasticPolicy& policy, Env& env, int episodes,
                               uint64_t seed);

// The trainer registered as "trpo".
TrainResult train_trpo(const TrainRequest& req);

// Shared by the trpo/gail/bc trainers: the file (or defaults) with overrides, then the run
// folder (ConfigError when it already holds a summary.json).
ConfigFile load_request_config(const TrainRequest& req, const std::string& algo);
std::filesystem::path make_run_dir(const TrainRequest& req, const std::string& env,
                                   const std::string& algo, uint64_t seed);

}  // namespace gairl
