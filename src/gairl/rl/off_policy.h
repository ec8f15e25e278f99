// The one off-policy loop under DQN and TD3 (and, with another RewardModel, under DQND/TD3D,
// DQNH/TD3H and GAIRL's Part 2): act → store → update → evaluate, in phases of `train_freq`
// environment steps as Stable-Baselines3 runs them, so published hyperparameters mean the same.
//
//   while env_steps < total_steps:
//     collect train_freq steps (uniformly random actions before learning_starts, then the
//       agent's exploratory action); store (obs, a, r_env, next_obs, terminated, truncated)
//     if env_steps > learning_starts: gradient_steps × { sample a batch, relabel its rewards
//       with the RewardModel, one agent update }
//     evaluate with the true reward every eval_freq steps
//
// Bootstrapping: agents use (1 − terminated) in their targets; a truncated step (time limit)
// keeps its bootstrap term, and its next_obs is the last observation of the episode, not the
// reset one. Observers see every step, episode, training phase and evaluation, and may run extra
// work there (GAIRL Part 2: the feedback source watches steps, the human reward net trains after
// each phase) or stop the loop.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/setting_limits.h"
#include "gairl/core/space.h"
#include "gairl/nn/tensor.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/replay_buffer.h"
#include "gairl/rl/reward_model.h"

namespace gairl {

class Env;
struct SettingsContext;

struct OffPolicyConfig {
  int64_t total_steps = 100'000;  // environment steps to train for (SB3's total_timesteps)
  int64_t learning_starts = 100;  // random actions and no updates until this many steps (SB3: 100)
  int train_freq = 1;             // environment steps per collection phase (SB3: 1 step)
  int gradient_steps = 1;         // updates per phase; -1: as many as steps collected (SB3: 1)
  int64_t eval_freq = 10'000;  // env steps between evaluations with the true reward; 0: final only
  int eval_episodes = 10;      // episodes per evaluation
  int64_t eval_seed = 1'000'000;  // seed of the first evaluation episode (episode i: eval_seed + i)
  int recent_episodes = 100;      // window of the recent training return (SB3's stats_window_size)

  template <class V>
  void visit(V& v) {
    v("total_steps", total_steps, limits::kSteps);
    v("learning_starts", learning_starts, limits::kStepsOrZero);
    v("train_freq", train_freq, limits::kSteps);
    v("gradient_steps", gradient_steps, Limit{-1, 10'000});
    v("eval_freq", eval_freq, limits::kStepsOrZero);
    v("eval_episodes", eval_episodes, limits::kEpisodes);
    v("eval_seed", eval_seed, limits::kSeed);
    v("recent_episodes", recent_episodes, limits::kEpisodes);
  }
  void validate(const SettingsContext& c) const;
};

// What a learner offers the loop. Implementations: Dqn (rl/dqn.h), Td3 (rl/td3.h).
class OffPolicyAgent {
 public:
  virtual ~OffPolicyAgent() = default;
  virtual std::string algo() const = 0;  // "dqn", "td3"
  virtual int batch_size() const = 0;    // transitions per update
  virtual int buffer_size() const = 0;   // replay capacity the agent was configured with
  // The training action: ε-greedy (DQN) or with Gaussian noise (TD3).
  virtual Action explore(const Vec& obs, Rng& rng) = 0;
  // The evaluation action: greedy / deterministic.
  virtual Action act(const Vec& obs) const = 0;
  // After every environment step (schedules; DQN's target updates count env steps as in SB3).
  virtual void on_env_step(int64_t env_steps, int64_t total_steps) = 0;
  // One gradient step on a batch whose `reward` the loop has filled.
  virtual void update(const TransitionBatch& batch, Rng& rng) = 0;
  virtual int64_t updates() const = 0;  // gradient steps done
  // The evaluation policy as it would be saved (rl/policy.h).
  virtual Policy policy() const = 0;
  // Extra networks saved beside the policy (the demonstrators' oracle: DQN's Q network is the
  // policy itself; TD3's critic), as named tensors; empty for none.
  virtual TensorMap extra_tensors() const { return {}; }
  // Names of the running statistics (e.g. "losses/critic_loss") and their means since the last
  // call (NaN where no update ran).
  virtual std::vector<std::string> stat_names() const = 0;
  virtual std::vector<double> take_stats() = 0;
  // The first quantity that is not finite after the updates since take_stats() (a loss by its
  // stat name, or a network's weights), "" when all are: the loop stops a diverged learner.
  virtual std::string non_finite() const { return ""; }
  // Everything an update depends on (networks, targets, optimiser moments, counters, schedules).
  virtual void save_state(TensorMap& tensors, nlohmann::json& state) const = 0;
  virtual void load_state(const TensorMap& tensors, const nlohmann::json& state,
                          const std::string& source) = 0;
};

// One environment step as observers see it (references are valid during the call only).
struct StepEvent {
  int64_t env_steps;  // steps so far, this one included
  int64_t episode;    // 0-based index of the training episode the step belongs to
  int episode_step;   // 0-based index of the step in its episode
  const Vec& obs;
  const Action& action;
  const Vec& action_flat;  // Space::encode(action)
  double env_reward;
  const Vec& next_obs;
  bool terminated, truncated;
  bool random;  // a uniformly random warm-up action (before learning_starts)
};

struct EpisodeEvent {
  int64_t env_steps;
  int64_t episode;  // 0-based index of the episode that ended
  double env_return;
  int length;
  bool terminated;  // false: truncated
};

struct PhaseEvent {
  int64_t env_steps;
  int64_t updates;     // gradient steps so far
  int gradient_steps;  // done in this phase (0 before learning_starts)
};

struct EvalEvent {
  int64_t env_steps;
  int64_t updates;
  const EvalResult& result;
};

class OffPolicyLoop;

// Hooks into the loop. Every method has an empty default; a method may call loop.request_stop().
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void on_step(OffPolicyLoop&, const StepEvent&) {}
  virtual void on_episode(OffPolicyLoop&, const EpisodeEvent&) {}
  // After the updates of a phase: extra work (train another network, checkpoint, log).
  virtual void after_phase(OffPolicyLoop&, const PhaseEvent&) {}
  virtual void on_eval(OffPolicyLoop&, const EvalEvent&) {}
};

class OffPolicyLoop {
 public:
  // Keeps references to every argument; they must outlive the loop. `env` is the training
  // environment, `eval_env` a second instance for evaluations (never used for learning). Throws
  // ConfigError when the buffer, the agent and the environment do not fit together.
  OffPolicyLoop(const OffPolicyConfig& config, OffPolicyAgent& agent, Env& env, Env& eval_env,
                const RewardModel& reward, ReplayBuffer& buffer, Rng& rng);

  void add_observer(LoopObserver* observer);

  // Seeds the training environment and starts its first episode (a fresh run). A resumed run
  // calls load_state() instead.
  void begin(uint64_t env_seed);
  // Runs phases until total_steps (or, when stop_at >= 0, until at least stop_at steps), or until
  // an observer requests a stop. Returns whether total_steps was reached. May be called again.
  // TrainingDiverged (naming the algorithm, the env step and the quantity) when the agent's
  // losses or weights are not finite after a phase's updates, before that phase is evaluated or
  // shown to the observers (so no checkpoint or policy of the diverged state is written).
  bool run(int64_t stop_at = -1);
  void request_stop() { stop_requested_ = true; }
  bool finished() const { return env_steps_ >= config_.total_steps; }

  // An evaluation now (eval_episodes episodes of the agent's act() on eval_env from eval_seed);
  // observers are told.
  EvalResult evaluate_now();

  const OffPolicyConfig& config() const { return config_; }
  OffPolicyAgent& agent() { return agent_; }
  ReplayBuffer& buffer() { return buffer_; }
  Rng& rng() { return rng_; }
  int64_t env_steps() const { return env_steps_; }
  int64_t updates() const { return agent_.updates(); }
  int64_t episodes() const { return episodes_; }  // training episodes finished
  int64_t evaluations() const { return evaluations_; }
  const std::optional<EvalResult>& last_eval() const { return last_eval_; }
  // Mean true return of the last recent_episodes training episodes (NaN before the first).
  double recent_return() const;
  const Vec& current_obs() const { return obs_; }
  const Env& env() const { return env_; }  // the training environment (scene() of the last step)

  // Checkpoint: agent, replay buffer, run Rng, counters, recent returns and the training
  // environment's position (its RNG state at the episode start and the actions since, replayed
  // on load, so the episode continues exactly where it was).
  void save_state(TensorMap& tensors, nlohmann::json& state) const;
  // Restores a state saved with the same configuration; IoError naming `source` for a malformed
  // state, InvalidState when the replayed episode does not reproduce the saved observation.
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& source);

 private:
  void start_episode();
  void collect_step();
  int train_phase(int collected);
  void check_finite() const;
  void maybe_evaluate(bool force);
  Action random_action();

  OffPolicyConfig config_;
  OffPolicyAgent& agent_;
  Env& env_;
  Env& eval_env_;
  const RewardModel& reward_;
  ReplayBuffer& buffer_;
  Rng& rng_;
  const Space& act_space_;
  std::vector<LoopObserver*> observers_;

  bool begun_ = false;
  bool stop_requested_ = false;
  int64_t env_steps_ = 0;
  int64_t episodes_ = 0;
  int64_t evaluations_ = 0;
  int64_t next_eval_ = 0;
  std::optional<EvalResult> last_eval_;
  std::deque<double> recent_;

  Vec obs_;
  Vec flat_;
  double episode_return_ = 0;
  int episode_length_ = 0;
  std::string episode_rng_state_;       // training env's RNG state before this episode's reset
  std::vector<float> episode_actions_;  // flat actions of this episode so far (for replay)

  TransitionBatch batch_;
};

}  // namespace gairl
