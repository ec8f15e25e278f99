// Learning thresholds (long; skipped under ASan): DQN's median final evaluation over three seeds
// reaches 475 on CartPole-v1 (and the zoo workload takes SB3's step counts); TD3 with the paper's
// 2×100 networks lifts InvertedDoublePendulum-v4 far above a random policy within 20,000 steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/off_policy_train.h"

namespace gairl {
namespace {
namespace fs = std::filesystem;

fs::path learns_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("gairl_learns_test_" + name);
  fs::remove_all(d);
  return d;
}

// The median of three values.
double median3(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[1];
}

// rl-baselines3-zoo's CartPole-v1 DQN workload, run as SB3 runs it: the same env steps (whole
// 256-step phases) and the same number of gradient steps. Its evaluations are not a learning
// threshold: with lr 2.3e-3 they swing between ~100 and 500 at 50k steps on every seed, in SB3's
// semantics too (docs/performance.md) — DqnLearns.* below holds the learning threshold.
TEST(DqnLearns, ZooSettingTakesSb3sStepsAndGradientSteps) {
  TrainRequest req;
  req.algo = "dqn";
  req.config = find_data("configs/bench/sb3-zoo-dqn-cartpole.toml");
  req.seed = 0;
  req.out_dir = learns_dir("dqn-zoo");
  req.progress = false;
  const TrainResult r = train_dqn(req);
  EXPECT_EQ(r.summary["env_steps"].get<int64_t>(), 50'176);  // whole 256-step phases, as SB3
  EXPECT_EQ(r.summary["updates"].get<int64_t>(), 24'704);    // SB3's count for this setting
  fs::remove_all(req.out_dir);
}

// The DQN of `gairl run`'s Part 2 (the zoo setting with Double DQN, lr 1e-3, 80k steps) on the
// true reward: the median over seeds 0-2 of the final evaluation (20 episodes) reaches 475 of
// CartPole-v1's 500 — not the best of many evaluations (2026-12-18, portable build: 500, 500,
// 500; a random policy scores ~20).
TEST(DqnLearns, CartPoleMedianFinalEvaluationOfThreeSeedsReaches475) {
  std::vector<double> finals;
  for (int64_t seed : {0, 1, 2}) {
    TrainRequest req;
    req.algo = "dqn";
    req.config = find_data("configs/bench/sb3-zoo-dqn-cartpole.toml");
    req.seed = seed;
    req.steps = 80'000;
    req.out_dir = learns_dir("dqn-" + std::to_string(seed));
    req.progress = false;
    req.overrides = {"dqn.learning_rate=1e-3", "dqn.double_dqn=true", "loop.eval_freq=0",
                     "loop.eval_episodes=20"};
    const TrainResult r = train_dqn(req);
    finals.push_back(r.summary["eval"]["mean"].get<double>());
    fs::remove_all(req.out_dir);
  }
  EXPECT_GE(median3(finals), 475.0)
      << "final evaluations of seeds 0-2: " << finals[0] << ", " << finals[1] << ", " << finals[2];
}

TEST(Td3Learns, InvertedDoublePendulumFarAboveRandomIn20kSteps) {
  // A uniformly random policy scores about 50–60 here (episodes end after ~7 steps).
  auto env = make_env("InvertedDoublePendulum-v4");
  Rng rng(0);
  const EvalResult random = evaluate(
      *env, [&](const Vec&) { return Action::box(Vec::Constant(1, float(rng.uniform(-1, 1)))); },
      20, 1'000'000);
  EXPECT_LT(random.mean, 100.0);

  TrainRequest req;
  req.algo = "td3";
  req.env_id = "InvertedDoublePendulum-v4";
  req.seed = 0;
  req.steps = 20'000;
  req.out_dir = learns_dir("td3");
  req.progress = false;
  req.overrides = {"loop.learning_starts=1000", "loop.eval_freq=0", "loop.eval_episodes=10",
                   "run.checkpoint_freq=0"};
  const TrainResult r = train_td3(req);
  // Threshold: 10× the random policy's return, 500 (the task's maximum is about 9,360).
  EXPECT_GE(r.summary["eval"]["mean"].get<double>(), 500.0)
      << r.summary["eval"].dump() << " random " << random.mean;
  fs::remove_all(req.out_dir);
}

}  // namespace
}  // namespace gairl
