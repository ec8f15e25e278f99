// run_part2's keep_best (the live server's session pace): the policy kept and evaluated is the
// best by the curve's evaluations, the last policy's final evaluation is reported beside it, and
// training itself is the same as without it.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gairl/envs/registry.h"
#include "gairl/pipeline/part2.h"

namespace gairl {
namespace {

// A copy of the agent's policy at each curve evaluation, with its step and return.
struct Part2EvalRecorder : LoopObserver {
  struct Point {
    int64_t step;
    double mean;
    Policy policy;
  };
  std::vector<Point> points;
  void on_eval(OffPolicyLoop& loop, const EvalEvent& e) override {
    points.push_back({e.env_steps, e.result.mean, loop.agent().policy()});
  }
};

GairlRunConfig keep_best_config() {
  GairlRunConfig c = default_gairl_config();
  c.part2.total_steps = 4000;
  c.part2.learning_starts = 500;
  c.part2.train_freq = 64;
  c.part2.gradient_steps = 32;
  c.dqn.buffer_size = 5000;
  c.dqn.net.hidden = {32, 32};
  c.dqn.exploration_fraction = 0.2;
  c.eval.curve_freq = 500;
  c.eval.curve_episodes = 2;
  c.eval.final_episodes = 5;
  c.eval.test_runs = 2;
  return c;
}

struct Part2KeepBestRun {
  Part2Result result;
  std::vector<Part2EvalRecorder::Point> points;
};

Part2KeepBestRun run_keep_best(const GairlRunConfig& c, bool keep_best) {
  const EnvReward reward;
  Curve curve("unused", false);
  Part2EvalRecorder rec;
  Part2Context p{.config = c, .reward = reward, .seed = 7, .name = "gairl", .curve = curve};
  p.observers.push_back(&rec);
  p.keep_best = keep_best;
  Part2KeepBestRun r{run_part2(p), std::move(rec.points)};
  return r;
}

bool same_params(const Policy& a, const Policy& b) {
  const Mlp &x = a.net(), &y = b.net();
  return x.num_params() == y.num_params() && (x.params().array() == y.params().array()).all();
}

TEST(Part2KeepBest, KeepsAndEvaluatesTheBestCurvePolicyAndReportsTheLast) {
  const GairlRunConfig c = keep_best_config();
  const Part2KeepBestRun last = run_keep_best(c, false), best = run_keep_best(c, true);
  // Without it: the last policy, nothing "kept".
  EXPECT_FALSE(last.result.kept.has_value());
  ASSERT_FALSE(last.points.empty());
  // Training is the same with it (the keeper draws no random numbers).
  ASSERT_EQ(best.points.size(), last.points.size());
  for (size_t i = 0; i < best.points.size(); ++i)
    EXPECT_EQ(best.points[i].mean, last.points[i].mean) << "evaluation " << i;
  // The kept one is the latest of the best evaluations.
  size_t want = 0;
  for (size_t i = 0; i < best.points.size(); ++i)
    if (best.points[i].mean >= best.points[want].mean) want = i;
  // This run's best evaluation is not its last: the two policies differ.
  std::string curve;
  for (const auto& pt : best.points) curve += " " + std::to_string(pt.mean);
  EXPECT_LT(want + 1, best.points.size()) << curve;
  EXPECT_LT(best.points.back().mean, best.points[want].mean) << curve;
  const auto& chosen = best.points[want];
  ASSERT_TRUE(best.result.kept.has_value());
  EXPECT_EQ(best.result.kept->env_steps, chosen.step);
  EXPECT_EQ(best.result.kept->curve_return, chosen.mean);
  ASSERT_TRUE(best.result.policy.has_value());
  EXPECT_TRUE(same_params(*best.result.policy, chosen.policy));
  // The final evaluation is the kept policy's; the last policy's is the run without it.
  std::unique_ptr<Env> env = make_env(c.env);
  const Policy& kept = chosen.policy;
  const FinalEval direct = final_eval(
      *env, [&kept](const Vec& o) { return kept.act(o); }, c.eval);
  EXPECT_EQ(best.result.final.eval.mean, direct.eval.mean);
  EXPECT_EQ(best.result.final.eval.returns, direct.eval.returns);
  EXPECT_EQ(best.result.kept->last.eval.returns, last.result.final.eval.returns);
  const nlohmann::json j = part2_kept_json(*best.result.kept, 30000);
  EXPECT_EQ(j["policy"], "best");
  EXPECT_EQ(j["env_steps"], 30000 + chosen.step);
  EXPECT_EQ(j["last"]["mean"], last.result.final.eval.mean);
}

}  // namespace
}  // namespace gairl
