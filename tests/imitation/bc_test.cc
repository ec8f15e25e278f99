// Behavioural cloning: early stopping keeps the best held-out epoch, continuous fits (Gaussian
// NLL and MSE) recover a known linear expert, bad data is refused, the saved policy acts as the
// trained one, and cloning the CartPole controller balances the pole (*Learns*).
#include "gairl/imitation/bc.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "cartpole_demos.h"
#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {
namespace {

using testing::cartpole_demos;

// Box(2) expert a = W·s + noise on 3-dimensional states, as ExpertData.
ExpertData linear_expert(int n, double noise, uint64_t seed) {
  Rng rng(seed);
  Mat W(2, 3);  // dynamic: fixed-size temporaries trip GCC 12's false AVX-512 array-bounds
  W << 0.5f, -0.3f, 0.2f, 0.1f, 0.4f, -0.6f;
  ExpertData x;
  x.obs.resize(3, n);
  x.raw_actions.resize(2, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 3; ++i) x.obs(i, j) = static_cast<float>(rng.normal());
    x.raw_actions.col(j) = W * x.obs.col(j);
    for (int i = 0; i < 2; ++i) x.raw_actions(i, j) += static_cast<float>(noise * rng.normal());
  }
  x.actions = x.raw_actions;
  return x;
}

double mse_on(StochasticPolicy pi, const ExpertData& x) {
  double sum = 0;
  Vec raw;
  for (int j = 0; j < x.size(); ++j) {
    pi.mode(x.obs.col(j), raw);
    sum += (raw - x.raw_actions.col(j)).squaredNorm();
  }
  return sum / x.size();
}

TEST(Bc, GaussianNllRecoversALinearExpertAndItsNoise) {
  const ExpertData train = linear_expert(2000, 0.1, 1), test = linear_expert(500, 0.1, 2);
  BcConfig c;
  c.max_epochs = 60;
  Bc bc(Space::box(3, -10, 10), Space::box(2, -5, 5), c, 3);
  const BcResult r = bc.fit(train);
  EXPECT_EQ(r.train_pairs + r.validation_pairs, 2000);
  EXPECT_EQ(r.validation_pairs, 400);
  EXPECT_LT(mse_on(bc.policy(), test), 4 * 2 * 0.01);  // noise variance is 0.01 per dimension
  // The learnt σ approaches the noise's 0.1 (from the initial 1).
  for (int i = 0; i < 2; ++i) EXPECT_LT(std::exp(bc.policy().log_std()[i]), 0.3);
}

TEST(Bc, MseFitsTheMeanAndSetsSigmaFromResiduals) {
  const ExpertData train = linear_expert(2000, 0.05, 4), test = linear_expert(500, 0.05, 5);
  BcConfig c;
  c.max_epochs = 60;
  c.continuous_loss = BcContinuousLoss::kMse;
  Bc bc(Space::box(3, -10, 10), Space::box(2, -5, 5), c, 6);
  bc.fit(train);
  EXPECT_LT(mse_on(bc.policy(), test), 4 * 2 * 0.0025);
  for (int i = 0; i < 2; ++i) {
    const double sigma = std::exp(bc.policy().log_std()[i]);
    EXPECT_GT(sigma, 0.03);
    EXPECT_LT(sigma, 0.15);
  }
}

TEST(Bc, EarlyStoppingKeepsTheBestHeldOutEpoch) {
  // Few pairs and a large network overfit quickly; patience 3 must stop long before 300 epochs.
  const ExpertData train = linear_expert(60, 0.5, 7);
  BcConfig c;
  c.patience = 3;
  c.max_epochs = 300;
  c.validation_fraction = 0.5;
  Bc bc(Space::box(3, -10, 10), Space::box(2, -5, 5), c, 8);
  const BcResult r = bc.fit(train);
  EXPECT_LT(r.epochs, 300);
  EXPECT_EQ(r.epochs, r.best_epoch + c.patience);
  EXPECT_GT(r.validation_loss, 0);
}

TEST(Bc, RefusesDataThatDoesNotFitThePolicy) {
  const ExpertData x = linear_expert(50, 0.1, 1);
  Bc bc(Space::box(4, -10, 10), Space::box(2, -5, 5), BcConfig{}, 1);
  try {
    bc.fit(x);
    FAIL() << "no error";
  } catch (const ShapeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("3-value observations"), std::string::npos) << m;
    EXPECT_NE(m.find("(4,)"), std::string::npos) << m;
  }
  // A loss that is none is refused where the settings are read.
  try {
    settings_from_json<BcConfig>({{"continuous_loss", "l1"}},
                                 SettingsContext{"bc.json", "", nullptr});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "bc.json: continuous_loss must be \"nll\" or \"mse\" (got \"l1\")");
  }
}

TEST(Bc, SavedPolicyActsAsTheTrainedOne) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  BcConfig c;
  c.max_epochs = 5;
  Bc bc(env->observation_space(), env->action_space(), c, 2);
  bc.fit(x);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gairl_bc_test_" + std::to_string(::getpid()));
  bc.policy().to_policy("bc", "CartPole-v1").save(dir);
  const Policy loaded = Policy::load(dir);
  EXPECT_EQ(loaded.kind(), PolicyKind::kCategorical);
  EXPECT_EQ(loaded.algo(), "bc");
  ASSERT_TRUE(loaded.obs_normalizer.has_value());
  StochasticPolicy pi = bc.policy();
  Vec raw;
  for (int j = 0; j < x.size(); j += 37) {
    const Vec o = x.obs.col(j);
    EXPECT_EQ(loaded.act(o).index, pi.mode(o, raw));
  }
  std::filesystem::remove_all(dir);
}

TEST(BcLearns, CartPoleFromTheShippedOptimalDemonstrations) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(testing::shipped_demos("CartPole-v1", "optimal"), *env, "demos");
  Bc bc(env->observation_space(), env->action_space(), BcConfig{}, 0);
  const BcResult r = bc.fit(x);
  EXPECT_GT(r.validation_accuracy, 0.95);
  EXPECT_GE(testing::evaluate_mode(bc.policy(), "CartPole-v1", 10), 475);
}

}  // namespace
}  // namespace gairl
