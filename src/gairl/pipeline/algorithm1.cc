// The paper's Algorithm 1, Parts 1 and 2, each step beside the line of the algorithm it is. The
// paper's pseudocode is quoted in the comments that start with "Line".
#include "gairl/pipeline/algorithm1.h"

#include <algorithm>
#include <chrono>

#include "gairl/core/streams.h"
#include "gairl/pipeline/rewards.h"

namespace gairl {

void label_demonstrations(const ExpertData& demos, LabelledPairs& b1, LabelledPairs& b2) {
  // Lines 1–2: "Assign a human reward of R_h = +1 to all the state-action pairs [s_d, a_d] from
  // E; store all the tuples [s_d, a_d, +1] in B1, B2 respectively."
  b1.add_demonstrations(demos.obs, demos.actions);
  b2.add_demonstrations(demos.obs, demos.actions);
}

void update_h(Algorithm1& a, LabelledPairs& buffer, const char* phase) {
  // Lines 6 / 17: "If receive human feedback R_h with respect to [s, a] from τ_i: store
  // [s, a, R_h] in B1 / B2" (the feedback log first: durable before it is learnt from).
  if (!a.channel.store_feedback(buffer)) return;
  // Lines 7–8 / 18–19: "Randomly sample a batch of [s, a, R_h] from B1 / B2; update H using
  // RMSprop with loss L_hrn" (the paper's L_hrn, the mean squared error of H against R_h).
  const HumanRewardTrainStats st = a.h.train(buffer);
  a.channel.count_h_updates(st.updates);
  if (a.o.on_h) a.o.on_h(a.h);
  if (a.o.on_metrics)
    a.o.on_metrics(LiveMetrics{phase, st.loss, a.channel.counts().h_updates, {}, {}});
}

Part1Result gairl_part1(Algorithm1& a, const std::function<void(const GailRound&)>& on_round) {
  const auto t0 = std::chrono::steady_clock::now();
  Gail& gail = a.gail;
  // Line 11's reward in GAIRL: c_gail + α₁·H (Eq. 6 with Part 1's small α₁, so H barely shapes
  // TRPO), D and H live.
  const HumanRewardModel h(a.h);
  const GairlReward part1_reward(gail.c_gail(), h, a.c.alpha1);
  gail.set_policy_reward(&part1_reward);
  const Space& action_space = gail.generator().env().action_space();
  // Line 5: "Sample agent trajectories τ_i from π_i" — TRPO collects them step by step, and each
  // step is shown to the trainer here, whose feedback arrives on the steps shown before.
  gail.set_step_hook([&](const GeneratedStep& s) {
    a.channel.observe(s.episode, s.step, s.obs, s.action, s.result.obs, s.result.reward,
                      s.result.terminated, s.result.truncated);
    if (a.part1_transitions)  // part2.prefill = "demos+part1"
      a.part1_transitions->add(s.obs, action_space.encode(s.action).data(), s.result.reward,
                               s.result.obs, s.result.terminated, s.result.truncated);
    // Lines 6–8, every feedback.train_every steps: B1 ← the feedback that arrived; H ← RMSprop.
    if (a.channel.batch_due()) update_h(a, a.b1, "part1");
    if (a.o.on_step)
      a.o.on_step(LiveStep{"part1", s.episode, s.step, s.env, s.result.reward, s.result.terminated,
                           s.result.truncated, a.c.alpha1,
                           step_reward(part1_reward, s.obs, action_space.encode(s.action),
                                       s.result.obs, s.result.reward)});
  });
  // The live display's copies of π_i (the generator's mode) and D_i, before the first round and
  // after each; of H before any feedback (update_h hands it over after each training).
  auto hand_policy = [&] {
    if (a.o.on_policy)
      a.o.on_policy(
          LivePolicy{"part1", stochastic_act(gail.generator().policy()), gail.total_steps()});
    if (a.o.on_d) a.o.on_d(gail.discriminator());
  };
  hand_policy();
  if (a.o.on_h) a.o.on_h(a.h);
  Part1Result r;
  // Lines 3–4: "i = 0; repeat" (within Part 1's budget of gail.total_steps env steps).
  while (gail.total_steps() < a.c.gail.total_steps) {
    // Lines 5–11, one GAIL round: collect τ_i from π_i (line 5; lines 6–8 in the hook above);
    // line 10, "update D_i using Adam with loss −(E_τi[log D_i(s, a)] + E_τE[log(1 − D_i(s, a))])";
    // line 11, "update π_i using TRPO" on part1_reward (c_gail from D_{i+1}).
    const GailRound round = gail.round();
    ++r.rounds;  // line 12: "i = i + 1"
    r.accuracy = {{"expert", round.accuracy.expert}, {"generator", round.accuracy.generator}};
    if (a.o.on_metrics)
      a.o.on_metrics(LiveMetrics{"part1",
                                 {},
                                 a.channel.counts().h_updates,
                                 round.accuracy.expert,
                                 round.accuracy.generator});
    hand_policy();
    if (on_round) on_round(round);
    // Line 13: "until meet discriminator requirements": D's expert and generator accuracies both
    // reach gail.stop_expert_accuracy and gail.stop_generator_accuracy (0.99).
    if (round.converged) {
      r.converged = true;
      break;
    }
  }
  // Lines 6–8 once more, for the feedback that arrived after the last batch.
  update_h(a, a.b1, "part1");
  // Line 14: "D = D_i" — the caller takes gail.frozen_reward() for Part 2.
  gail.set_policy_reward(nullptr);
  gail.set_step_hook({});
  r.env_steps = gail.total_steps();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.feedback = a.channel.counts();
  return r;
}

namespace {

// Lines 16–20 on each step of the Part 2 agent: the step is shown to the trainer, and every
// feedback.train_every steps the feedback that arrived goes to B2 and H learns from it.
class Algorithm1Part2Feedback : public LoopObserver {
 public:
  explicit Algorithm1Part2Feedback(Algorithm1& a) : a_(a) {}
  void on_step(OffPolicyLoop&, const StepEvent& e) override {
    a_.channel.observe(static_cast<int>(e.episode), e.episode_step, e.obs, e.action, e.next_obs,
                       e.env_reward, e.terminated, e.truncated);
    if (a_.channel.batch_due()) update_h(a_, a_.b2, "part2");
  }

 private:
  Algorithm1& a_;
};

}  // namespace

Part2Result gairl_part2(Algorithm1& a, const RewardModel& d_frozen, const Part2Stage& s) {
  // Part 2's episodes follow Part 1's in the feedback's numbering.
  a.channel.start_part(a.channel.next_episode());
  a.source.start_part2();
  const int episode_offset = a.channel.next_episode();
  // Line 21's reward, Eq. 6: c_gairl(s, a) = c_gail(s, a) + α·H(s, a), with c_gail from D as
  // Part 1 left it (frozen) and H live: it keeps learning from B2.
  const HumanRewardModel h(a.h);
  const GairlReward c_gairl(d_frozen, h, a.c.alpha);
  // A checkpoint of the agent also holds H, B2, the channel with its source and the log's length.
  const GairlCheckpointParts parts{a.h, a.b2, a.channel};
  AgentCheckpoints ck = s.checkpoints;
  ck.extra = [&](TensorMap& tensors, nlohmann::json& state) {
    parts.save(tensors, state, static_cast<uint64_t>(std::filesystem::file_size(s.log_file)));
  };
  if (s.from) parts.load(*s.from, ck.file);
  Algorithm1Part2Feedback feedback(a);
  Part2Context p{a.c, c_gairl, stream_seed(static_cast<uint64_t>(a.c.seed), Stream::kGairlAgent),
                 "gairl", s.curve};
  p.offset = s.part1_steps;
  p.log = s.log;
  p.checkpoints = &ck;
  p.from = s.from;
  p.stop = s.stop;
  p.live = &a.o.on_step;
  p.eval = &a.o.on_eval;
  p.policy = &a.o.on_policy;
  p.policy_every = std::max<int64_t>(1, a.o.policy_every);
  p.keep_best = a.o.keep_best_part2;
  p.episode_offset = episode_offset;
  if (a.part1_transitions) p.prefill.push_back(a.part1_transitions);  // the oldest first
  if (a.demo_transitions) p.prefill.push_back(a.demo_transitions);
  if (a.c.feedback.part2) p.observers.push_back(&feedback);  // lines 16–20 (feedback.part2)
  // Lines 15–16 and 21–23: "while policy improves" (here: for part2.total_steps env steps),
  // "sample agent trajectories τ_i from π_i", "update π_i using DQN/TD3 with reward c_gairl",
  // "i = i + 1" — the off-policy loop (rl/off_policy.h) with c_gairl as its reward.
  Part2Result r = run_part2(p);
  // Lines 17–19 once more, for the feedback that arrived after the last batch.
  if (a.c.feedback.part2) update_h(a, a.b2, "part2");
  return r;
}

}  // namespace gairl
