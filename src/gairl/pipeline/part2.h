// One off-policy agent's training on a given reward (the GAIRL agent of Algorithm 1's Part 2 and
// the DQND/TD3D and DQNH/TD3H baselines) and the helpers the run's agents share: the stochastic
// policies' evaluation action, the final evaluation, one step's reward for the live page.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/imitation/dataset.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/pipeline/agent_jobs.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/off_policy.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/reward_model.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl {

// The stochastic policy's evaluation action (its mode), on a copy of the policy.
ActFn stochastic_act(const StochasticPolicy& pi);

// The final evaluation of an agent: the paper's metric, the mean true return over
// eval.final_episodes, and its stability analysis, eval.test_runs further episodes.
struct FinalEval {
  EvalResult eval;
  EvalResult test_runs;
};
FinalEval final_eval(Env& env, const ActFn& act, const PipelineEvalConfig& c);
// As an agent's summary entry holds it: {"eval": {episodes, mean, std}, "test_runs": {runs,
// mean, variance, returns}}.
nlohmann::json final_eval_json(const FinalEval& e);

// One step's reward under `model`: the live page's per-step GAIRL reward.
double step_reward(const RewardModel& model, const Vec& obs, const Vec& action_flat,
                   const Vec& next_obs, double env_reward);

// The replay capacity the Part 2 agent is configured with: [dqn] buffer_size for discrete
// actions, [td3] buffer_size for continuous ones.
int part2_buffer_size(const GairlRunConfig& c, const Space& action_space);

// part2.prefill: the demonstrations as transitions, in their order: `x`'s pairs (what D sees:
// one-hot or clipped actions) with `d`'s rewards, next observations and end flags (`x` is
// expert_data(d, …)).
ReplayBuffer demo_transitions(const Dataset& d, const ExpertData& x);

// What one off-policy agent's training is given. The references must outlive run_part2.
struct Part2Context {
  const GairlRunConfig& config;
  const RewardModel& reward;  // what the agent optimises
  uint64_t seed = 0;          // the agent's stream (stream_seed(run seed, Stream::k…Agent))
  std::string name = "";      // "gairl", "dqnd", …: in progress lines and errors
  Curve& curve;               // a point every eval.curve_freq env steps …
  int64_t offset = 0;         // … at Part 1's env steps + the agent's
  std::function<void(const std::string&)> log = {};  // progress lines; may be empty
  const AgentCheckpoints* checkpoints = nullptr;     // in-training checkpoints; null: none
  const LoadedAgentCheckpoint* from = nullptr;       // continue from this one of them
  const JobStop* stop = nullptr;  // polled every step (AgentStopped): another agent failed
  // See every step before the curve and the live hook do (the GAIRL agent: its feedback).
  std::vector<LoopObserver*> observers = {};
  // The live page's hook (the GAIRL agent), with the episodes numbered from `episode_offset`.
  const std::function<void(const LiveStep&)>* live = nullptr;
  int episode_offset = 0;
  // The live page's other hooks (the GAIRL agent): its curve evaluations, and a copy of its
  // greedy policy at its first step and every `policy_every` steps.
  const std::function<void(const LiveEval&)>* eval = nullptr;
  const std::function<void(const LivePolicy&)>* policy = nullptr;
  int64_t policy_every = 500;
  // Keep the best policy by the curve's greedy evaluations (the latest of equal ones) instead of
  // the last: the final evaluation runs on it, and the last policy's is reported beside it.
  // The live server's session pace sets it; `gairl run` keeps the last (the paper's form).
  bool keep_best = false;
  // part2.prefill (the GAIRL agent): transitions the replay buffer holds before the first step,
  // these buffers' in order; the buffer's capacity grows by their number (up to the agent's
  // buffer_size). A run continued from a checkpoint has them in the checkpoint's buffer.
  std::vector<const ReplayBuffer*> prefill = {};
};

// Which Part 2 policy a keep_best run kept: the curve evaluation that chose it (its env step
// in Part 2 and mean return) and the last policy's final evaluation.
struct Part2Kept {
  int64_t env_steps = 0;
  double curve_return = 0;
  FinalEval last;
};

struct Part2Result {
  FinalEval final;
  int64_t env_steps = 0;
  double wall_s = 0;              // training and final evaluation, over every attempt
  std::optional<Policy> policy;   // the final policy (kept for the GAIRL agent): the last, or
                                  // with keep_best the best one `final` evaluated
  std::optional<Part2Kept> kept;  // keep_best and a curve evaluation happened
  int64_t prefilled = 0;          // transitions the buffer held before the first step
};
// Part2Result::kept as an agent's summary entry "kept" holds it: {"policy": "best", "env_steps"
// (the run's, Part 1's `offset` added), "curve_return", "last": {episodes, mean, std}}.
nlohmann::json part2_kept_json(const Part2Kept& k, int64_t offset);

// Trains a DQN (discrete actions) or TD3 agent for part2.total_steps on `p.reward`, then its
// final evaluation. TrainingDiverged names the agent (and its kept checkpoint).
Part2Result run_part2(const Part2Context& p);

}  // namespace gairl
