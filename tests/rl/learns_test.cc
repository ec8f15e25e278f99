// Learning thresholds (long; skipped under ASan): DQN with rl-baselines3-zoo's CartPole-v1
// setting reaches an evaluation mean >= 475 within 50,000 steps; TD3 with the paper's 2×100
// networks lifts InvertedDoublePendulum-v4 far above a random policy within 20,000 steps.
#include <gtest/gtest.h>

#include <algorithm>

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

TEST(DqnLearns, CartPoleZooSettingReaches475Within50kSteps) {
  TrainRequest req;
  req.algo = "dqn";
  req.config = find_data("configs/bench/sb3-zoo-dqn-cartpole.toml");
  req.seed = 0;
  req.out_dir = learns_dir("dqn");
  req.progress = false;
  // Evaluations every 8 phases. DQN on CartPole oscillates between ~500 and ~120 once it has
  // learnt (seed 0's final evaluation is one of the low ones: docs/performance.md), so the test
  // asks that an evaluation reaches 475, as the issue states it, and that most of the late ones
  // are far above a random policy (~20).
  req.overrides = {"loop.eval_episodes=20", "loop.eval_freq=2048"};
  const TrainResult r = train_dqn(req);
  EXPECT_LE(r.summary["env_steps"].get<int64_t>(), 50'176);  // whole 256-step phases, as SB3
  EXPECT_EQ(r.summary["updates"].get<int64_t>(), 24'704);    // SB3's count for this setting
  double best = 0;
  int late = 0, late_good = 0;
  for (const auto& e : r.summary["evaluations"]) {
    best = std::max(best, e["mean"].get<double>());
    if (e["env_steps"].get<int64_t>() >= 25'000) {
      ++late;
      late_good += e["mean"].get<double>() >= 100.0;
    }
  }
  EXPECT_GE(best, 475.0) << r.summary.dump();
  EXPECT_GE(2 * late_good, late) << r.summary.dump();
  fs::remove_all(req.out_dir);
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
