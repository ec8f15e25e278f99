// Evaluation: seeded episodes are reproducible and independent of what ran before; mean and std
// are those of the returns.
#include "gairl/rl/evaluate.h"

#include <gtest/gtest.h>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/policy.h"

namespace gairl {
namespace {

TEST(Evaluate, SeededEpisodesAreReproducible) {
  auto env = make_env("CartPole-v1");
  Rng rng(0);
  // An observation-dependent rule, so the returns depend on the start states.
  const ActFn act = [](const Vec& o) { return Action::discrete(o[2] + 0.3f * o[3] > 0 ? 1 : 0); };
  const EvalResult a = evaluate(*env, act, 5, 42);
  env->reset(999);  // whatever ran before
  const EvalResult b = evaluate(*env, act, 5, 42);
  EXPECT_EQ(a.returns, b.returns);
  const EvalResult c = evaluate(*env, act, 5, 43);
  EXPECT_EQ(a.returns[1], c.returns[0]);  // episode i is seeded with seed + i
  const auto [m, s] = mean_std(a.returns);
  EXPECT_DOUBLE_EQ(a.mean, m);
  EXPECT_DOUBLE_EQ(a.std, s);
  EXPECT_EQ(a.lengths.size(), 5u);
  EXPECT_DOUBLE_EQ(a.returns[0], a.lengths[0]);  // CartPole: +1 per step
  EXPECT_THROW(evaluate(*env, act, 0, 1), ConfigError);
}

TEST(Evaluate, MeanStdIsThePopulationStatistic) {
  const auto [m, s] = mean_std({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(m, 2.5);
  EXPECT_DOUBLE_EQ(s, std::sqrt(1.25));
}

TEST(Evaluate, PolicyOnItsOwnEnvironmentAndSpaceMismatch) {
  MlpConfig c;
  c.sizes = {4, 2};
  const Policy p(PolicyKind::kQGreedy, Mlp(c), Space::box(4, -5.0f, 5.0f), Space::discrete(2),
                 "dqn", "CartPole-v1");
  // CartPole's observation bounds differ from this policy's: the mismatch is an error.
  EXPECT_THROW(evaluate(p, 1, 0), ConfigError);
  auto env = make_env("CartPole-v1");
  const Policy q(PolicyKind::kQGreedy, Mlp(c), env->observation_space(), env->action_space(), "dqn",
                 "CartPole-v1");
  const EvalResult r = evaluate(q, 3, 0);  // zero network: always action 0, falls quickly
  EXPECT_EQ(r.episodes, 3);
  EXPECT_LT(r.mean, 20);
}

}  // namespace
}  // namespace gairl
