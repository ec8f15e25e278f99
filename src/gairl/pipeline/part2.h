// One Part 2 agent's training and the helpers the GAIRL trainer's stages share (internal to the
// pipeline layer: gairl_trainer.cc is the user).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "gairl/pipeline/feedback_channel.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/reward_model.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl {

// The stochastic policy's evaluation action (its mode), on a copy of the policy.
ActFn stochastic_act(const StochasticPolicy& pi);
// The final evaluation: {"eval": mean over final_episodes, "test_runs": variance over test_runs}.
nlohmann::json final_eval(Env& env, const ActFn& act, const PipelineEvalConfig& c);
// One step's reward under `model`: the live page's per-step GAIRL reward.
double step_reward(const RewardModel& model, const Vec& obs, const Vec& action_flat,
                   const Vec& next_obs, double env_reward);

struct Part2Result {
  nlohmann::json final;
  int64_t env_steps = 0;
  double wall_s = 0;             // training and final evaluation, over every attempt
  std::optional<Policy> policy;  // the final policy (kept for the GAIRL agent)
};

// Trains a DQN (discrete actions) or TD3 agent for part2.total_steps on `reward`: curve points
// every eval.curve_freq steps (shifted by `offset`, Part 1's steps), steps to `channel` when
// given (the GAIRL agent's feedback), the live hook with episodes numbered from
// `episode_offset`, checkpoints per `ck`, continuing from `from` when given.
Part2Result run_part2(const GairlRunConfig& c, const RewardModel& reward, uint64_t seed,
                      Curve& curve, int64_t offset, FeedbackChannel* channel,
                      const std::function<void(const std::string&)>& log, const std::string& name,
                      const std::function<void(const LiveStep&)>* live = nullptr,
                      int episode_offset = 0, const AgentCheckpoints* ck = nullptr,
                      const LoadedAgentCheckpoint* from = nullptr);

}  // namespace gairl
