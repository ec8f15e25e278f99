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
//   [run]   OnPolicyRunSection below (checkpoints; the same keys as dqn's and td3's [run])
// `--resume DIR` continues a killed run from DIR/checkpoint.safetensors (written after the policy
// update that passes each multiple of run.checkpoint_freq, and at the end) to the same numbers as
// an uninterrupted run; GAIL's trainer (imitation/gail_train.h) checkpoints the same way.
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

// The checkpoints of a trpo or gail run.
struct OnPolicyRunSection {
  int64_t checkpoint_freq = 50'000;  // env steps between checkpoints (--checkpoint-every); 0: at
                                     // the end only
  bool keep_checkpoints = false;     // also keep each as checkpoints/step_NNNNNNNNN.safetensors

  template <class V>
  void visit(V& v) {
    v("checkpoint_freq", checkpoint_freq, limits::kStepsOrZero);
    v("keep_checkpoints", keep_checkpoints);
  }
};

struct TrpoRunConfig {
  std::string algo = "trpo";
  std::string env = "";             // task id (--env overrides); required somewhere
  int64_t seed = 0;                 // the run's seed (--seed overrides)
  int64_t total_steps = 1'000'000;  // env steps (--steps overrides; paper: 1M low-dim tasks)
  TrpoConfig trpo;
  OnPolicyEvalConfig eval;
  OnPolicyRunSection run;

  template <class V>
  void visit(V& v) {
    v("algo", algo);
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("total_steps", total_steps, limits::kSteps);
    v("trpo", trpo);
    v("eval", eval);
    v("run", run);
  }
  void validate(const SettingsContext& c) const;
};

// Writes what a TRPO-generator run leaves behind while it trains: monitor.csv rows for every
// finished training episode, evaluations with the true reward when due, one progress.csv row per
// record() call, the progress line, best_policy/ at every new best evaluation; and the
// checkpoints of the run (checkpoint.safetensors: the learner's state and the recorder's).
class OnPolicyRecorder {
 public:
  // `columns` are the algorithm's own progress columns, after the common ones. `resumed`: the
  // "run" object of the checkpoint a resumed run continues from (its files are cut back to what
  // the checkpoint knew; IoError naming `source` for a missing field); null for a new run.
  OnPolicyRecorder(std::filesystem::path dir, std::string algo, const std::string& env_id,
                   const OnPolicyEvalConfig& config, bool progress, int64_t total_steps,
                   std::vector<std::string> columns, OnPolicyRunSection checkpoints = {0, false},
                   const nlohmann::json* resumed = nullptr, const std::string& source = "");

  // After record(): true when a checkpoint is due at `steps` (each multiple of
  // checkpoints.checkpoint_freq passed), advancing the schedule.
  bool checkpoint_due(int64_t steps);
  // Writes DIR/checkpoint.safetensors: the learner's `tensors`/`state` (Trpo or Gail save_state,
  // plus anything of the trainer's own) with the recorder's state under "run"; with
  // keep_checkpoints also as checkpoints/step_N.safetensors (N: `steps`).
  void write_checkpoint(const TensorMap& tensors, nlohmann::json state, int64_t steps) const;

  // After a policy update (TRPO) or a round (GAIL); `values` match the columns given above.
  void record(const Trpo& trpo, const TrpoUpdateStats& st, const std::vector<double>& values);
  // Evaluates unless the last evaluation was at this step, saves policy/ and ends the line.
  const EvalResult& finish(const Trpo& trpo);
  // The summary of a finished run of `trpo` (the generator, for GAIL): counts, wall time, the
  // final evaluation, the evaluations and "policy"; the trainer adds its own extra fields.
  RunSummary summary(const Trpo& trpo, const std::string& env, int64_t seed,
                     nlohmann::json config) const;

  // Mean true return of the last `recent_episodes` training episodes (NaN before the first).
  double recent_return(const Trpo& trpo) const;
  const nlohmann::json& evaluations() const { return evaluations_; }
  const EvalResult& last_eval() const { return last_eval_; }
  double wall_s() const { return wall_before_ + clock_.seconds(); }  // resumed segments summed
  double eval_wall_s() const { return eval_s_; }                     // of which evaluating

 private:
  void evaluate(const Trpo& trpo);
  void restore(const nlohmann::json& r, const std::string& source);

  std::filesystem::path dir_;
  std::string algo_;
  OnPolicyEvalConfig config_;
  int64_t total_steps_;
  std::unique_ptr<Env> eval_env_;
  MonitorCsv monitor_;
  ProgressCsv progress_;
  ProgressLine line_;
  Stopwatch clock_;
  double wall_before_ = 0;
  OnPolicyRunSection checkpoints_;
  int64_t next_checkpoint_ = 0;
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

// The checkpoint kind of the trpo and gail trainers (read_resumed_run checks it).
inline constexpr const char* kOnPolicyCheckpointFormat = "gairl-on-policy-checkpoint";
inline constexpr int kOnPolicyCheckpointVersion = 1;

}  // namespace gairl
