// The table of per-task facts (task_profile.h says what each column means and what a new task
// needs). Sources: N and α from the paper (Section IV; the learning curves' captions), the
// entry points from Gymnasium 0.29's registry (gymnasium/envs/__init__.py), the references from
// docs/reproduction.md ("Optimal").
#include "gairl/envs/task_profile.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/envs/custom_envs.h"

namespace gairl {

namespace {

// Gymnasium's LunarLander gives exactly +100 on the last step when the lander came to rest and
// -100 when it crashed or flew out of view; nothing else tells the two ends apart.
constexpr OutcomeRules kLanderEnds{EndOutcome::kByTerminalReward, EndOutcome::kNone};
constexpr OutcomeRules kFallIsFailure{EndOutcome::kFailure, EndOutcome::kNone};

NormalisationReference from_demonstrator(std::string note, double low = 0) {
  return {ReferenceKind::kDemonstrator, 0, low, -1, std::move(note)};
}

std::vector<TaskProfile> make_task_profiles() {
  // In a note, "{}" is replaced by the shipped optimal demonstrator's measured return
  // ("205.5 ± 85.8 over 100 episodes"), read from its policy.json (experiment/report_data.cc).
  return {
      {"CartPole-v1", 2,
       // Failure: the pole fell or the cart left before the limit; goal: the 500-step limit
       // reached balanced.
       {EndOutcome::kFailure, EndOutcome::kGoal}, 1.0, 0.0, "CO", "CS",
       "gymnasium.envs.classic_control.cartpole:CartPoleEnv", nlohmann::json::object(),
       {ReferenceKind::kFixed, 500, 0, 0,
        "maximum return (500 steps); the optimal DQN demonstrator scores {}"}},
      {"MountainCar-v0", 6,
       // Goal: the car reached the flag.
       {EndOutcome::kGoal, EndOutcome::kNone}, 1.0, 0.0, "MC", "MC",
       "gymnasium.envs.classic_control.mountain_car:MountainCarEnv", nlohmann::json::object(),
       // Dividing by a negative optimum would invert the scale: 0 is -200.
       from_demonstrator("optimal DQN demonstrator, {}; 0 = -200, an episode that never "
                         "reaches the flag",
                         -200)},
      {"LunarLander-v2", 5, kLanderEnds, 1.0, 0.0, "LL", "LL",
       "gymnasium.envs.box2d.lunar_lander:LunarLander", nlohmann::json::object(),
       from_demonstrator("optimal DQN demonstrator, {}")},
      {"LunarLanderContinuous-v2", 5, kLanderEnds, 1.0, kContinuousJudgementMargin, "LL", "LL",
       "gymnasium.envs.box2d.lunar_lander:LunarLander", {{"continuous", true}},
       // No demonstrator is shipped for it.
       {ReferenceKind::kFixed, 200, 0, -1, "Gymnasium reward_threshold 200 (stand-in)"}},
      {"InvertedDoublePendulum-v4", 4, kFallIsFailure, 0.5, kContinuousJudgementMargin, "IDP",
       "IDP", "gymnasium.envs.mujoco.inverted_double_pendulum_v4:InvertedDoublePendulumEnv",
       nlohmann::json::object(), from_demonstrator("optimal TD3 demonstrator, {}")},
      {"Hopper-v4", 5, kFallIsFailure, 0.5, kContinuousJudgementMargin, "HP", "HP",
       "gymnasium.envs.mujoco.hopper_v4:HopperEnv", nlohmann::json::object(),
       // The shipped demonstrator (100k TD3 steps) mostly stands still: a misleading "1".
       {ReferenceKind::kFixed, 3800, 0, -1,
        "Gymnasium reward_threshold 3800 (stand-in: the shipped demonstrator scores {})"}},
      {"HalfCheetah-v4", 5,
       // It never terminates: neither goal nor failure.
       {EndOutcome::kNone, EndOutcome::kNone}, 0.5, kContinuousJudgementMargin, "HC", "HC",
       "gymnasium.envs.mujoco.half_cheetah_v4:HalfCheetahEnv", nlohmann::json::object(),
       from_demonstrator("optimal TD3 demonstrator, {}")},
  };
}

}  // namespace

const std::vector<TaskProfile>& task_profiles() {
  static const std::vector<TaskProfile> kTaskProfiles = make_task_profiles();
  return kTaskProfiles;
}

const TaskProfile* find_task_profile(const std::string& id) {
  for (const TaskProfile& p : task_profiles())
    if (p.id == id) return &p;
  return find_custom_task_profile(id);
}

const TaskProfile& task_profile(const std::string& id, const std::string& what) {
  if (const TaskProfile* p = find_task_profile(id)) return *p;
  std::string known;
  for (const TaskProfile& p : task_profiles()) known += (known.empty() ? "" : ", ") + p.id;
  throw ConfigError(fmt::format("{}unknown task '{}' (no per-task facts); known: {}",
                                what.empty() ? "" : what + ": ", id, known));
}

}  // namespace gairl
