// The paper's Algorithm 1 (GAIRL), top to bottom: gairl_part1 is Part 1 (the paper's lines 1–14),
// gairl_part2 is Part 2 (lines 15–23; the paper numbers Part 2 on from Part 1).
//   Part 1  GAIL with feedback: the generator's steps are shown to the feedback source, H learns
//           from B1 (RMSprop on L_hrn), D from the demonstrations (Adam), TRPO on c_gail + α₁·H
//           (small α₁), until D's expert and generator accuracies both reach 0.99.
//   Part 2  DQN (discrete actions) or TD3 (Box) on c_gairl = c_gail + α·H (the paper's Eq. 6)
//           with D frozen, H still learning from B2 as feedback arrives on the agent's own steps.
// run_gairl (gairl_trainer.cc) builds what they work on; the stage runner (stage_runner.h) keeps
// the run's records and checkpoints around them; the GAIRL agent's stage (stage_agents.h) calls
// Part 2.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "gairl/feedback/feedback_source.h"
#include "gairl/feedback/human_reward_net.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/imitation/gail.h"
#include "gairl/pipeline/feedback_channel.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/part2.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/rl/replay_buffer.h"
#include "gairl/rl/reward_model.h"

namespace gairl {

// What Algorithm 1 works on (its "Input" line), built by run_gairl. References: all outlive it.
struct Algorithm1 {
  const GairlRunConfig& c;
  Gail& gail;                // the agent's policy π (TRPO generator) and the discriminator D
  HumanRewardNet& h;         // the human reward net H
  LabelledPairs& b1;         // B1, H's buffer in Part 1
  LabelledPairs& b2;         // B2, H's buffer in Part 2
  FeedbackSource& source;    // who gives R_h: the simulated trainer, a replayed log or a person
  FeedbackChannel& channel;  // shows the agent's steps to `source`, gathers its R_h
  const GairlRunOptions& o;  // the live page's hooks: on_step, on_metrics
  // part2.prefill (not in the paper): the demonstrations' transitions, and a buffer Part 1 adds
  // its generator's steps to; null where the setting leaves them out.
  const ReplayBuffer* demo_transitions = nullptr;
  ReplayBuffer* part1_transitions = nullptr;
};

// Lines 1–2: R_h = +1 for every demonstrated pair [s_d, a_d], stored in B1 and in B2.
void label_demonstrations(const ExpertData& demos, LabelledPairs& b1, LabelledPairs& b2);

// Lines 6–8 (Part 1, `buffer` B1) and 17–19 (Part 2, B2): the feedback R_h that arrived since the
// last call is stored as [s, a, R_h] in `buffer`, then H takes its RMSprop steps on L_hrn over
// minibatches drawn from it. Nothing when no feedback arrived.
void update_h(Algorithm1& a, LabelledPairs& buffer, const char* phase);

struct Part1Result {
  bool converged = false;   // stopped by D's accuracies (false: Part 1's budget was spent)
  int rounds = 0;           // GAIL rounds (i at the end)
  nlohmann::json accuracy;  // D's last accuracies {"expert", "generator"}; null before a round
  int64_t env_steps = 0;
  double wall_s = 0;
  FeedbackCounts feedback;  // the feedback Part 1 took
};

// Part 1, lines 3–14 (label_demonstrations did lines 1–2). `on_round` sees each round after it
// (the learning curves' points).
Part1Result gairl_part1(Algorithm1& a, const std::function<void(const GailRound&)>& on_round);

// What the GAIRL agent's stage gives Part 2 (stage_runner.h has where each comes from).
struct Part2Stage {
  Curve& curve;                                 // curves/gairl.csv
  const AgentCheckpoints& checkpoints;          // its in-training checkpoints
  const LoadedAgentCheckpoint* from;            // continue from this one (null: from the start)
  int64_t part1_steps;                          // the curve's offset
  std::function<void(const std::string&)> log;  // progress lines
  std::filesystem::path log_file;  // the feedback log (its length goes into checkpoints)
  const JobStop* stop = nullptr;   // polled every step: the run is ending by another's error
};

// Part 2, lines 15–23, on `d_frozen`, D as Part 1 left it (line 14). With part2.prefill (not the
// paper's form) the agent's buffer starts with Part 1's steps, then the demonstrations'.
Part2Result gairl_part2(Algorithm1& a, const RewardModel& d_frozen, const Part2Stage& s);

}  // namespace gairl
