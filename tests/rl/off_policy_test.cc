// The shared loop's semantics: what is stored at episode ends, when updates run, warm-up actions,
// reward relabelling, observers, evaluations; and the bootstrap rule of DQN's and TD3's targets
// (γ·Q(s') after a truncation, none after a termination).
#include "gairl/rl/off_policy.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <memory>

#include "fake_agent.h"
#include "gairl/core/error.h"
#include "gairl/rl/dqn.h"
#include "gairl/rl/td3.h"
#include "test_envs.h"
#include "test_vec.h"

namespace gairl {
namespace {

using testing::FakeAgent;
using testing::vals;
using testing::WalkEnv;

struct Recorder : LoopObserver {
  int steps = 0, random_steps = 0, episodes = 0, phases = 0, evals = 0;
  int64_t stop_after_phases = -1;
  std::vector<EpisodeEvent> ends;
  void on_step(OffPolicyLoop&, const StepEvent& e) override {
    ++steps;
    random_steps += e.random;
    EXPECT_EQ(e.env_steps, steps);
  }
  void on_episode(OffPolicyLoop&, const EpisodeEvent& e) override {
    ++episodes;
    ends.push_back(e);
  }
  void after_phase(OffPolicyLoop& loop, const PhaseEvent&) override {
    if (++phases == stop_after_phases) loop.request_stop();
  }
  void on_eval(OffPolicyLoop&, const EvalEvent&) override { ++evals; }
};

struct ConstantReward : RewardModel {
  void reward(const RewardBatch& b, Vec& out) const override {
    out = Vec::Constant(b.obs.cols(), 7.0f);
  }
  std::string name() const override { return "seven"; }
};

OffPolicyConfig small_loop() {
  OffPolicyConfig c;
  c.total_steps = 40;
  c.learning_starts = 0;
  c.train_freq = 1;
  c.gradient_steps = 1;
  c.eval_freq = 0;
  c.eval_episodes = 1;
  return c;
}

TEST(OffPolicyLoop, TerminationIsStoredAsTerminatedWithTheFinalObservation) {
  WalkEnv env(false, 10, 3.0f), eval_env(false, 10, 3.0f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(1));
  ReplayBuffer buf(100, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 6;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.begin(5);
  loop.run();
  TransitionBatch t;
  buf.gather({0, 1, 2, 3}, t);
  // Steps of +1 from ~0: the third reaches 3 and terminates; the fourth starts a new episode.
  EXPECT_EQ(t.terminated[2], 1);
  EXPECT_EQ(t.truncated[2], 0);
  EXPECT_GE(t.next_obs(0, 2), 3.0f);  // the last observation, not the reset one
  EXPECT_LT(t.obs(0, 3), 0.011f);     // the next transition starts from the reset
  EXPECT_EQ(t.terminated[0] + t.terminated[1], 0);
  EXPECT_EQ(loop.episodes(), 2);
}

TEST(OffPolicyLoop, TimeLimitIsStoredAsTruncatedNotTerminated) {
  WalkEnv env(false, 4, 3.0f), eval_env(false, 4, 3.0f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));  // stays
  ReplayBuffer buf(100, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 8;
  Recorder rec;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.add_observer(&rec);
  loop.begin(5);
  loop.run();
  TransitionBatch t;
  buf.gather({3, 7}, t);
  EXPECT_EQ(t.truncated[0], 1);
  EXPECT_EQ(t.terminated[0], 0);
  EXPECT_EQ(t.truncated[1], 1);
  ASSERT_EQ(rec.ends.size(), 2u);
  EXPECT_FALSE(rec.ends[0].terminated);
  EXPECT_EQ(rec.ends[0].length, 4);
}

TEST(OffPolicyLoop, UpdatesFollowLearningStartsTrainFreqAndGradientSteps) {
  WalkEnv env(false, 1000, 1e6f), eval_env(false, 1000, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 100;
  c.learning_starts = 20;
  c.train_freq = 4;
  c.gradient_steps = 3;
  Recorder rec;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.add_observer(&rec);
  loop.begin(0);
  loop.run();
  // 25 phases of 4 steps; those ending at 24 … 100 (> learning_starts) train: 20 × 3 updates.
  EXPECT_EQ(loop.env_steps(), 100);
  EXPECT_EQ(agent.updates(), 60);
  EXPECT_EQ(rec.phases, 25);
  EXPECT_EQ(rec.random_steps, 20);  // steps 1 … 20 act uniformly at random
  EXPECT_EQ(agent.explores, 80);
  EXPECT_EQ(agent.last_step_seen, 100);
}

TEST(OffPolicyLoop, ADivergedLearnerStopsBeforeItsStateReachesTheObservers) {
  WalkEnv env(false, 1000, 1e6f), eval_env(false, 1000, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));
  agent.diverge_at = 7;  // during the phase ending at step 12 (updates 6 … 8)
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 100;
  c.train_freq = 4;
  c.gradient_steps = 3;
  c.eval_freq = 4;
  Recorder rec;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.add_observer(&rec);
  loop.begin(0);
  try {
    loop.run();
    FAIL() << "no TrainingDiverged";
  } catch (const TrainingDiverged& e) {
    EXPECT_STREQ(e.what(),
                 "fake diverged at env step 12 (update 9): losses/x is not finite; training "
                 "stopped before saving that state (lower the learning rate)");
  }
  // The observers (checkpoints, curves, policies) saw the two finite phases only.
  EXPECT_EQ(rec.phases, 2);
  EXPECT_EQ(rec.evals, 2);
}

TEST(OffPolicyLoop, DqnAndTd3ReportNonFiniteWeights) {
  for (bool continuous : {false, true}) {
    WalkEnv env(continuous, 10, 3.0f);
    Rng rng(3);
    std::unique_ptr<OffPolicyAgent> agent;
    if (continuous)
      agent = std::make_unique<Td3>(Td3Config{}, env.observation_space(), env.action_space(),
                                    "WalkBox-v0", rng);
    else
      agent = std::make_unique<Dqn>(DqnConfig{}, env.observation_space(), env.action_space(),
                                    "Walk-v0", rng);
    EXPECT_EQ(agent->non_finite(), "");
    TensorMap t;
    nlohmann::json state = nlohmann::json::object();
    agent->save_state(t, state);
    Tensor& w = t.at(continuous ? "td3/actor" : "dqn/q");
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(w.data.data(), &nan, sizeof nan);
    agent->load_state(t, state, "test");
    EXPECT_EQ(agent->non_finite(),
              continuous ? "the actor's weights are" : "the Q network's weights are");
  }
}

TEST(OffPolicyLoop, GradientStepsMinusOneMeansOnePerCollectedStep) {
  WalkEnv env(false, 1000, 1e6f), eval_env(false, 1000, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 30;
  c.train_freq = 5;
  c.gradient_steps = -1;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.begin(0);
  loop.run();
  EXPECT_EQ(agent.updates(), 30);
}

TEST(OffPolicyLoop, PhasesMayOvershootTotalStepsLikeSb3) {
  WalkEnv env(false, 1000, 1e6f), eval_env(false, 1000, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 10;
  c.train_freq = 4;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.begin(0);
  EXPECT_TRUE(loop.run());
  EXPECT_EQ(loop.env_steps(), 12);
}

TEST(OffPolicyLoop, RewardsOfSampledBatchesComeFromTheRewardModel) {
  WalkEnv env(false, 1000, 1e6f), eval_env(false, 1000, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(1));
  ReplayBuffer buf(1000, 1, 2);
  ConstantReward seven;
  Rng rng(1);
  OffPolicyLoop loop(small_loop(), agent, env, eval_env, seven, buf, rng);
  loop.begin(0);
  loop.run();
  ASSERT_EQ(agent.last_rewards.size(), 4);
  EXPECT_TRUE((agent.last_rewards.array() == 7.0f).all());
  EXPECT_TRUE((agent.last_env_rewards.array() > 1.0f).all());  // the stored true rewards differ
}

TEST(OffPolicyLoop, ObserversSeeEveryStepAndCanStopTheLoop) {
  WalkEnv env(false, 4, 1e6f), eval_env(false, 4, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(0));
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.train_freq = 2;
  Recorder rec;
  rec.stop_after_phases = 5;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.add_observer(&rec);
  loop.begin(0);
  EXPECT_FALSE(loop.run());
  EXPECT_EQ(loop.env_steps(), 10);
  EXPECT_EQ(rec.steps, 10);
  EXPECT_EQ(rec.episodes, 2);
  rec.stop_after_phases = -1;
  EXPECT_TRUE(loop.run());  // continues to the end
  EXPECT_EQ(rec.steps, 40);
}

TEST(OffPolicyLoop, EvaluatesEveryEvalFreqSteps) {
  WalkEnv env(false, 4, 1e6f), eval_env(false, 4, 1e6f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(1));
  ReplayBuffer buf(1000, 1, 2);
  EnvReward reward;
  Rng rng(1);
  OffPolicyConfig c = small_loop();
  c.total_steps = 100;
  c.train_freq = 3;
  c.eval_freq = 25;
  c.eval_episodes = 2;
  Recorder rec;
  OffPolicyLoop loop(c, agent, env, eval_env, reward, buf, rng);
  loop.add_observer(&rec);
  loop.begin(0);
  loop.run();
  EXPECT_EQ(rec.evals, 4);  // after steps 27, 51, 75, 102
  ASSERT_TRUE(loop.last_eval().has_value());
  EXPECT_EQ(loop.last_eval()->episodes, 2);
  EXPECT_EQ(loop.last_eval()->lengths[0], 4);  // the time limit of eval_env
}

TEST(OffPolicyLoop, RejectsBufferThatDoesNotFitTheEnvironment) {
  WalkEnv env(false, 4, 3.0f), eval_env(false, 4, 3.0f);
  FakeAgent agent(env.observation_space(), env.action_space(), Action::discrete(1));
  ReplayBuffer buf(10, 2, 2);
  EnvReward reward;
  Rng rng(1);
  EXPECT_THROW(OffPolicyLoop(small_loop(), agent, env, eval_env, reward, buf, rng), ConfigError);
}

// One column per case: terminated, truncated, neither.
TransitionBatch bootstrap_batch(int act_rows, bool one_hot) {
  TransitionBatch b;
  b.obs.setConstant(1, 3, 0.5f);
  b.next_obs.resize(1, 3);
  b.next_obs << 1.0f, 2.0f, -1.0f;
  b.actions.setZero(act_rows, 3);
  if (one_hot) b.actions.row(1).setOnes();
  b.reward = vals({1.0f, 2.0f, 3.0f});
  b.env_reward = b.reward;
  b.terminated = vals({1, 0, 0});
  b.truncated = vals({0, 1, 0});
  b.indices = {0, 1, 2};
  return b;
}

TEST(DqnTargets, BootstrapAfterTruncationButNotAfterTermination) {
  DqnConfig c;
  c.gamma = 0.9;
  c.net.hidden = {8};
  Rng rng(2);
  Dqn dqn(c, Space::box(1, -10.0f, 10.0f), Space::discrete(2), "Walk-v0", rng);
  const TransitionBatch b = bootstrap_batch(2, true);
  Mat y;
  dqn.targets(b, y);
  const Mat qn = dqn.q_target().predict(b.next_obs);
  EXPECT_FLOAT_EQ(y(0, 0), 1.0f);                                // terminated: r only
  EXPECT_FLOAT_EQ(y(0, 1), 2.0f + 0.9f * qn.col(1).maxCoeff());  // truncated: r + γ max Q'(s')
  EXPECT_FLOAT_EQ(y(0, 2), 3.0f + 0.9f * qn.col(2).maxCoeff());
  EXPECT_NE(qn.col(1).maxCoeff(), 0.0f);
}

TEST(DqnTargets, DoubleDqnEvaluatesTheOnlineArgmaxWithTheTarget) {
  DqnConfig c;
  c.gamma = 0.5;
  c.net.hidden = {8};
  c.double_dqn = true;
  Rng rng(4);
  Dqn dqn(c, Space::box(1, -10.0f, 10.0f), Space::discrete(2), "Walk-v0", rng);
  // Make online and target differ: one update moves the online network only.
  TransitionBatch b = bootstrap_batch(2, true);
  dqn.update(b, rng);
  Mat y;
  dqn.targets(b, y);
  const Mat qn = dqn.q_target().predict(b.next_obs), qo = dqn.q().predict(b.next_obs);
  for (int j = 1; j < 3; ++j) {
    Eigen::Index a;
    qo.col(j).maxCoeff(&a);
    EXPECT_FLOAT_EQ(y(0, j), b.reward[j] + 0.5f * qn(a, j));
  }
}

TEST(Td3Targets, BootstrapAfterTruncationButNotAfterTermination) {
  Td3Config c;
  c.gamma = 0.9;
  c.target_policy_noise = 0;  // the target action is then π'(s') exactly
  c.actor.hidden = {8};
  c.critic.hidden = {8};
  Rng rng(3);
  Td3 td3(c, Space::box(1, -10.0f, 10.0f), Space::box(1, -2.0f, 2.0f), "WalkBox-v0", rng);
  const TransitionBatch b = bootstrap_batch(1, false);
  Mat y;
  td3.targets(b, rng, y);
  for (int j = 1; j < 3; ++j) {
    const Vec s = b.next_obs.col(j);
    const Vec a = td3.actor().forward(s);  // the target actor equals the actor before updates
    Vec in(2);
    in << s[0], a[0];
    const float q = std::min(td3.critic1().forward(in)[0], td3.critic2().forward(in)[0]);
    EXPECT_FLOAT_EQ(y(0, j), b.reward[j] + 0.9f * q);
  }
  EXPECT_FLOAT_EQ(y(0, 0), 1.0f);
}

TEST(Td3, ActorAndTargetsMoveOnlyEveryPolicyDelayUpdates) {
  Td3Config c;
  c.actor.hidden = {8};
  c.critic.hidden = {8};
  c.policy_delay = 2;
  c.tau = 0.25;  // large, so the Polyak step is far above float rounding
  Rng rng(3);
  Td3 td3(c, Space::box(1, -10.0f, 10.0f), Space::box(1, -2.0f, 2.0f), "WalkBox-v0", rng);
  const TransitionBatch b = bootstrap_batch(1, false);
  const Vec actor0 = td3.actor().params(), critic0 = td3.critic1().params();
  const Vec t_actor0 = td3.actor_target().params(), t_q10 = td3.critic1_target().params(),
            t_q20 = td3.critic2_target().params();
  // Targets start as copies of their networks.
  EXPECT_EQ(t_actor0, actor0);
  EXPECT_EQ(t_q10, critic0);
  EXPECT_EQ(t_q20, Vec(td3.critic2().params()));

  // Update 1 of 2: both critics learn; the actor and all three targets stay.
  td3.update(b, rng);
  EXPECT_EQ(Vec(td3.actor().params()), actor0);
  EXPECT_NE(Vec(td3.critic1().params()), critic0);
  EXPECT_EQ(Vec(td3.actor_target().params()), t_actor0);
  EXPECT_EQ(Vec(td3.critic1_target().params()), t_q10);
  EXPECT_EQ(Vec(td3.critic2_target().params()), t_q20);

  // Update 2: the actor moves, then every target takes one Polyak step towards its network:
  // θ' ← τ·θ + (1 − τ)·θ' (Fujimoto et al. 2018, Algorithm 1).
  td3.update(b, rng);
  EXPECT_NE(Vec(td3.actor().params()), actor0);
  EXPECT_EQ(td3.updates(), 2);
  const float tau = static_cast<float>(c.tau);
  auto polyak = [tau](const Vec& net, const Vec& target0) -> Vec {
    return tau * net + (1.0f - tau) * target0;
  };
  auto expect_near = [](const Vec& got, const Vec& want, const char* which) {
    ASSERT_EQ(got.size(), want.size()) << which;
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-6f) << which;
  };
  expect_near(td3.actor_target().params(), polyak(td3.actor().params(), t_actor0), "actor");
  expect_near(td3.critic1_target().params(), polyak(td3.critic1().params(), t_q10), "critic 1");
  expect_near(td3.critic2_target().params(), polyak(td3.critic2().params(), t_q20), "critic 2");
  EXPECT_NE(Vec(td3.actor_target().params()), t_actor0);
  EXPECT_NE(Vec(td3.critic1_target().params()), t_q10);
  EXPECT_NE(Vec(td3.critic2_target().params()), t_q20);
}

TEST(Td3, ActionsAreScaledToTheBoxBounds) {
  Td3Config c;
  c.actor.hidden = {4};
  c.critic.hidden = {4};
  Rng rng(3);
  Td3 td3(c, Space::box(1, -10.0f, 10.0f),
          Space::box(Vec::Constant(1, 0.0f), Vec::Constant(1, 4.0f)), "x", rng);
  Mat env_a(1, 3), s;
  env_a << 0.0f, 2.0f, 4.0f;
  td3.scale_actions(env_a, s);
  EXPECT_FLOAT_EQ(s(0, 0), -1.0f);
  EXPECT_FLOAT_EQ(s(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(s(0, 2), 1.0f);
  EXPECT_FLOAT_EQ(td3.unscale(Vec::Constant(1, 0.5f))[0], 3.0f);
  for (int i = 0; i < 50; ++i) {
    const Action a = td3.explore(Vec::Constant(1, 0.3f), rng);
    EXPECT_GE(a.values[0], 0.0f);
    EXPECT_LE(a.values[0], 4.0f);
  }
}

TEST(Dqn, EpsilonFollowsTheLinearScheduleAndTargetCopiesEveryInterval) {
  DqnConfig c;
  c.net.hidden = {4};
  c.exploration_fraction = 0.5;
  c.exploration_initial_eps = 1.0;
  c.exploration_final_eps = 0.1;
  c.target_update_interval = 3;
  Rng rng(5);
  Dqn dqn(c, Space::box(1, -10.0f, 10.0f), Space::discrete(2), "Walk-v0", rng);
  dqn.on_env_step(25, 100);
  EXPECT_NEAR(dqn.epsilon(), 1.0 - 0.9 * 0.5, 1e-12);
  dqn.on_env_step(60, 100);
  EXPECT_DOUBLE_EQ(dqn.epsilon(), 0.1);
  TransitionBatch b = bootstrap_batch(2, true);
  dqn.update(b, rng);
  EXPECT_NE(Vec(dqn.q().params()), Vec(dqn.q_target().params()));
  dqn.on_env_step(61, 100);  // not a multiple of 3
  EXPECT_NE(Vec(dqn.q().params()), Vec(dqn.q_target().params()));
  dqn.on_env_step(63, 100);
  EXPECT_EQ(Vec(dqn.q().params()), Vec(dqn.q_target().params()));
}

TEST(Dqn, UpdatesFitQOfTheTakenActionToItsTarget) {
  DqnConfig c;
  c.net.hidden = {16};
  c.learning_rate = 1e-2;
  c.gamma = 0.9;
  c.loss = DqnLoss::kMse;
  Rng rng(6);
  Dqn dqn(c, Space::box(1, -10.0f, 10.0f), Space::discrete(2), "Walk-v0", rng);
  TransitionBatch b = bootstrap_batch(2, true);
  b.terminated.setOnes();  // y = r: a fixed regression target
  for (int i = 0; i < 500; ++i) dqn.update(b, rng);
  const Mat q = dqn.q().predict(b.obs);
  // All three share obs 0.5 and action 1, with targets 1, 2, 3: the least-squares fit is 2.
  EXPECT_NEAR(q(1, 0), 2.0f, 0.05f);
  EXPECT_EQ(dqn.updates(), 500);
}

}  // namespace
}  // namespace gairl
