// GAIL: the demonstrations checks (other env, other shapes), the discriminator (label convention,
// c_gail formula, accuracies, learning to separate, frozen vs live reward), GAIL rounds and
// Part 1's stopping rule, determinism, and imitating CartPole-v1 (*Learns*).
#include "gairl/imitation/gail.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "cartpole_demos.h"
#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"

namespace gairl {
namespace {

using testing::cartpole_demos;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ExpertData, TheControllerIsAnExpert) {
  const Dataset d = cartpole_demos(10, 0);
  for (const Episode& e : d.episodes) EXPECT_EQ(e.steps(), 500);
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(d, *env, "demos/test");
  EXPECT_EQ(x.size(), 5000);
  EXPECT_EQ(x.episodes, 10);
  EXPECT_DOUBLE_EQ(x.return_mean, 500.0);
  EXPECT_EQ(x.actions.rows(), 2);
  for (int j = 0; j < x.size(); ++j) {
    EXPECT_EQ(x.actions(x.action_index[j], j), 1.0f);
    EXPECT_EQ(x.actions.col(j).sum(), 1.0f);
  }
}

TEST(ExpertData, DemonstrationsOfAnotherEnvAreRefusedNamingBoth) {
  const Dataset d = cartpole_demos(1, 0);
  auto mc = make_env("MountainCar-v0");
  const std::string m = message_of([&] { expert_data(d, *mc, "demos/cp"); });
  EXPECT_NE(m.find("demos/cp"), std::string::npos) << m;
  EXPECT_NE(m.find("CartPole-v1"), std::string::npos) << m;
  EXPECT_NE(m.find("MountainCar-v0"), std::string::npos) << m;
}

TEST(ExpertData, MismatchedShapesAreRefusedNamingBoth) {
  auto env = make_env("CartPole-v1");
  Dataset d = cartpole_demos(2, 0);
  Dataset bad_obs = d;
  bad_obs.episodes[1].observations.conservativeResize(3, Eigen::NoChange);
  std::string m = message_of([&] { expert_data(bad_obs, *env, "demos/x"); });
  EXPECT_NE(m.find("observation has 3 values"), std::string::npos) << m;
  EXPECT_NE(m.find("CartPole-v1 expects 4"), std::string::npos) << m;

  Dataset bad_act = d;
  bad_act.episodes[0].actions(0, 7) = 2;  // Discrete(2) has 0 and 1
  m = message_of([&] { expert_data(bad_act, *env, "demos/x"); });
  EXPECT_NE(m.find("action 2"), std::string::npos) << m;
  EXPECT_NE(m.find("Discrete(2)"), std::string::npos) << m;

  Dataset bad_space = d;
  bad_space.info.action_space = Space::discrete(3);
  m = message_of([&] { expert_data(bad_space, *env, "demos/x"); });
  EXPECT_NE(m.find("Discrete(3)"), std::string::npos) << m;
  EXPECT_NE(m.find("Discrete(2)"), std::string::npos) << m;

  Dataset empty = d;
  empty.episodes.clear();
  EXPECT_THROW(expert_data(empty, *env, "demos/x"), ConfigError);
}

// Generator pairs: the expert's states with the opposite action; expert pairs: the expert's.
struct Pairs {
  Mat obs, act;
};
Pairs expert_pairs(const ExpertData& x, int from, int n, bool flip) {
  Pairs p{x.obs.middleCols(from, n), Mat::Zero(2, n)};
  for (int j = 0; j < n; ++j)
    p.act(flip ? 1 - x.action_index[from + j] : x.action_index[from + j], j) = 1;
  return p;
}

TEST(Discriminator, LearnsTheLabelConventionAndCgailFollowsFromIt) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(4, 0), *env, "demos");
  Rng rng(1);
  DiscriminatorConfig c;
  c.lr = 3e-3;
  Discriminator d(env->observation_space(), env->action_space(), c, rng);
  // Expert pairs against the same states with the other action: D must learn the controller's
  // decision boundary, so it needs states from across the episodes (1000 training pairs).
  const Pairs e = expert_pairs(x, 0, 1000, false), g = expert_pairs(x, 0, 1000, true);
  const Pairs e_test = expert_pairs(x, 1400, 500, false), g_test = expert_pairs(x, 1400, 500, true);
  d.update_obs_stats(x.obs);
  double first_loss = 0, last_loss = 0;
  for (int i = 0; i < 600; ++i) {
    const DiscriminatorUpdateStats st = d.update(g.obs, g.act, e.obs, e.act);
    if (i == 0) first_loss = st.loss;
    last_loss = st.loss;
  }
  EXPECT_LT(last_loss, 0.5 * first_loss);
  const DiscriminatorAccuracy acc = d.accuracy(g_test.obs, g_test.act, e_test.obs, e_test.act);
  EXPECT_GT(acc.expert, 0.9);
  EXPECT_GT(acc.generator, 0.9);
  // σ(D) is the probability of "expert": positive logits on expert pairs, and c_gail is larger
  // there than on the generator's.
  RowVec de, dg;
  d.logits(e_test.obs, e_test.act, de);
  d.logits(g_test.obs, g_test.act, dg);
  EXPECT_GT(de.mean(), 0);
  EXPECT_LT(dg.mean(), 0);
  Vec ce, cg;
  d.c_gail(e_test.obs, e_test.act, ce);
  d.c_gail(g_test.obs, g_test.act, cg);
  EXPECT_GT(ce.mean(), 2 * cg.mean());
  for (int j = 0; j < 500; ++j) {
    EXPECT_NEAR(ce[j], -std::log(1.0 / (1.0 + std::exp(static_cast<double>(de[j]))) + 1e-8),
                1e-4 * (1 + ce[j]));
    EXPECT_GT(ce[j], 0);
  }
  // Accuracy is the share of correctly signed logits.
  EXPECT_DOUBLE_EQ(acc.expert, (de.array() > 0).cast<double>().mean());
  EXPECT_DOUBLE_EQ(acc.generator, (dg.array() < 0).cast<double>().mean());
}

TEST(Discriminator, TheRewardSettingPicksTheFormOfCgail) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  const Pairs e = expert_pairs(x, 0, 256, false), g = expert_pairs(x, 0, 256, true);
  // Three discriminators with the same seed and updates have the same logits; only the
  // reward they define differs.
  auto trained = [&](const char* form) {
    Rng rng(3);
    DiscriminatorConfig c;
    c.lr = 1e-3;
    c.reward = *setting_from_name<GailReward>(form);
    Discriminator d(env->observation_space(), env->action_space(), c, rng);
    d.update_obs_stats(x.obs);
    for (int i = 0; i < 100; ++i) d.update(g.obs, g.act, e.obs, e.act);
    return d;
  };
  const Discriminator paper = trained("paper"), logit = trained("logit"),
                      negative = trained("negative");
  RowVec d;
  paper.logits(x.obs, x.actions, d);
  Vec cp, cl, cn;
  paper.c_gail(x.obs, x.actions, cp);
  logit.c_gail(x.obs, x.actions, cl);
  negative.c_gail(x.obs, x.actions, cn);
  int pos = 0, neg = 0;
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    const double z = d[j];
    EXPECT_NEAR(cp[j], -std::log(1 / (1 + std::exp(z)) + 1e-8), 1e-4 * (1 + cp[j]));
    EXPECT_NEAR(cl[j], z, 1e-6 * (1 + std::abs(z)));
    EXPECT_NEAR(cn[j], std::log(1 / (1 + std::exp(-z)) + 1e-8), 1e-4 * (1 - cn[j]));
    // logit = paper + negative: log σ(z) − log σ(−z) = z.
    EXPECT_NEAR(cl[j], cp[j] + cn[j], 1e-4 * (1 + std::abs(z)));
    EXPECT_GE(cp[j], 0);
    EXPECT_LE(cn[j], 0);
    (z > 0 ? pos : neg) += 1;
  }
  EXPECT_GT(pos, 0);  // the signed form takes both signs here
  EXPECT_GT(neg, 0);
  // The name is checked where the settings are read, once.
  const std::string m = message_of([] {
    settings_from_json<DiscriminatorConfig>({{"reward", "gail"}},
                                            SettingsContext{"gail.json", "", nullptr});
  });
  EXPECT_EQ(m, "gail.json: reward must be \"paper\", \"logit\" or \"negative\" (got \"gail\")");
  EXPECT_EQ(settings_to_json(DiscriminatorConfig{})["reward"], "paper");
}

TEST(Discriminator, EntropyBonusKeepsLogitsSmaller) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  const Pairs e = expert_pairs(x, 0, 256, false), g = expert_pairs(x, 0, 256, true);
  auto train = [&](double coef) {
    Rng rng(4);
    DiscriminatorConfig c;
    c.lr = 1e-3;
    c.entropy_coef = coef;
    Discriminator d(env->observation_space(), env->action_space(), c, rng);
    DiscriminatorUpdateStats st;
    for (int i = 0; i < 300; ++i) st = d.update(g.obs, g.act, e.obs, e.act);
    return st.entropy;
  };
  EXPECT_GT(train(1.0), train(0.0) + 0.05);
}

TEST(Discriminator, RefusesBadShapes) {
  auto env = make_env("CartPole-v1");
  Rng rng(1);
  Discriminator d(env->observation_space(), env->action_space(), DiscriminatorConfig{}, rng);
  const Mat o = Mat::Zero(4, 8), a = Mat::Zero(2, 8);
  EXPECT_THROW(d.update(o, a, o.leftCols(7), a.leftCols(7)), ShapeError);
  EXPECT_THROW(d.update(Mat::Zero(3, 8), a, o, a), ShapeError);
  const std::string m = message_of([&] {
    RowVec out;
    d.logits(o, Mat::Zero(3, 8), out);
  });
  EXPECT_NE(m.find("Discrete(2)"), std::string::npos) << m;
}

TEST(Discriminator, SavedAndLoadedGivesTheSameRewards) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  Rng rng(9);
  Discriminator d(env->observation_space(), env->action_space(), DiscriminatorConfig{}, rng);
  const Pairs e = expert_pairs(x, 0, 128, false), g = expert_pairs(x, 0, 128, true);
  d.update_obs_stats(x.obs);
  for (int i = 0; i < 10; ++i) d.update(g.obs, g.act, e.obs, e.act);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gairl_disc_test_" + std::to_string(::getpid()));
  d.save(dir);
  const Discriminator back = Discriminator::load(dir);
  Vec a, b;
  d.c_gail(x.obs, x.actions, a);
  back.c_gail(x.obs, x.actions, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(back.obs_rms().count(), d.obs_rms().count());
  EXPECT_EQ(back.config().lr, d.config().lr);
  std::filesystem::remove(dir / "discriminator.safetensors");
  const std::string m = message_of([&] { Discriminator::load(dir); });
  EXPECT_NE(m.find("discriminator.safetensors"), std::string::npos) << m;
  std::filesystem::remove_all(dir);
  const std::string m2 = message_of([&] { Discriminator::load(dir); });
  EXPECT_NE(m2.find("discriminator.json"), std::string::npos) << m2;
}

TEST(DiscriminatorReward, FrozenCopyIgnoresLaterTraining) {
  auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  Rng rng(2);
  Discriminator d(env->observation_space(), env->action_space(), DiscriminatorConfig{}, rng);
  const Pairs e = expert_pairs(x, 0, 64, false), g = expert_pairs(x, 0, 64, true);
  DiscriminatorReward live(d);
  const DiscriminatorReward frozen = DiscriminatorReward::frozen(d);
  const Vec env_r = Vec::Ones(64);
  const RewardBatch batch{e.obs, e.act, e.obs, env_r};
  Vec r_live0, r_frozen0, r_live1, r_frozen1;
  live.reward(batch, r_live0);
  frozen.reward(batch, r_frozen0);
  EXPECT_EQ(r_live0, r_frozen0);
  for (int i = 0; i < 20; ++i) d.update(g.obs, g.act, e.obs, e.act);
  live.reward(batch, r_live1);
  frozen.reward(batch, r_frozen1);
  EXPECT_EQ(r_frozen1, r_frozen0);
  EXPECT_GT((r_live1 - r_live0).norm(), 1e-3);
  EXPECT_EQ(live.name(), "c_gail");
}

GailConfig small_gail() {
  GailConfig c;
  c.trpo.timesteps_per_batch = 256;
  c.g_steps = 2;
  c.d_steps = 2;
  return c;
}

TEST(Gail, RoundsCountStepsAndReportAccuracies) {
  auto env = make_env("CartPole-v1");
  ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
  Gail gail(std::move(env), std::move(x), small_gail(), 5);
  int before = 0;
  gail.set_before_policy_update([&](const TrpoBatch& b) {
    ++before;
    EXPECT_EQ(b.size(), 256);
  });
  int64_t hooked = 0;
  gail.set_step_hook([&](const GeneratedStep&) { ++hooked; });
  for (int i = 0; i < 3; ++i) {
    const GailRound r = gail.round();
    EXPECT_EQ(r.round, i);
    EXPECT_EQ(r.total_steps, (i + 1) * 512);
    EXPECT_GE(r.accuracy.expert, 0.0);
    EXPECT_LE(r.accuracy.expert, 1.0);
    EXPECT_GE(r.accuracy.generator, 0.0);
    EXPECT_LE(r.accuracy.generator, 1.0);
    EXPECT_GT(r.policy_reward_mean, 0.0);  // c_gail > 0 everywhere
  }
  EXPECT_EQ(before, 3);
  EXPECT_EQ(hooked, 3 * 512);
  EXPECT_EQ(gail.generator().updates(), 6);
}

TEST(Gail, Part1StopsAtTheAccuracyThresholdsOrTheBudget) {
  {
    GailConfig c = small_gail();
    c.stop_expert_accuracy = 0;
    c.stop_generator_accuracy = 0;
    auto env = make_env("CartPole-v1");
    ExpertData x = expert_data(cartpole_demos(1, 0), *env, "demos");
    Gail gail(std::move(env), std::move(x), c, 1);
    EXPECT_TRUE(gail.run_part1());
    EXPECT_EQ(gail.rounds(), 1);
  }
  {
    GailConfig c = small_gail();
    c.stop_expert_accuracy = 1;
    c.stop_generator_accuracy = 1;
    c.total_steps = 1500;
    auto env = make_env("CartPole-v1");
    ExpertData x = expert_data(cartpole_demos(1, 0), *env, "demos");
    Gail gail(std::move(env), std::move(x), c, 1);
    int rounds = 0;
    const bool by_accuracy = gail.run_part1([&](const GailRound& r) {
      ++rounds;
      EXPECT_FALSE(r.converged);  // a fresh D is not perfect on both sides
      return true;
    });
    EXPECT_FALSE(by_accuracy);
    EXPECT_EQ(rounds, 3);  // 512 steps a round: 512, 1024, 1536 ≥ 1500
    EXPECT_EQ(gail.total_steps(), 1536);
  }
}

TEST(Gail, PolicyRewardCanBeReplaced) {
  // GAIRL's Part 1 hands TRPO c_gail + α·H; here a constant reward shows it is the one used.
  struct Constant : RewardModel {
    void reward(const RewardBatch& b, Vec& out) const override {
      out = Vec::Constant(b.obs.cols(), 0.25f);
    }
    std::string name() const override { return "const"; }
  } constant;
  auto env = make_env("CartPole-v1");
  ExpertData x = expert_data(cartpole_demos(1, 0), *env, "demos");
  Gail gail(std::move(env), std::move(x), small_gail(), 2);
  gail.set_policy_reward(&constant);
  const GailRound r = gail.round();
  EXPECT_FLOAT_EQ(r.policy_reward_mean, 0.25);
}

TEST(Gail, SameSeedSameResult) {
  auto run = [](uint64_t seed) {
    auto env = make_env("CartPole-v1");
    ExpertData x = expert_data(cartpole_demos(1, 0), *env, "demos");
    Gail gail(std::move(env), std::move(x), small_gail(), seed);
    GailRound r;
    for (int i = 0; i < 2; ++i) r = gail.round();
    Vec p;
    gail.generator().policy().get_params(p);
    return std::make_pair(p, Vec(gail.discriminator().net().params()));
  };
  const auto a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first);
}

TEST(Gail, ACheckpointBetweenRoundsContinuesAsTheUnbrokenRun) {
  auto make = [](uint64_t seed) {
    auto env = make_env("CartPole-v1");
    ExpertData x = expert_data(cartpole_demos(2, 0), *env, "demos");
    return std::make_unique<Gail>(std::move(env), std::move(x), small_gail(), seed);
  };
  auto a = make(3);
  for (int i = 0; i < 2; ++i) a->round();
  TensorMap tensors;
  nlohmann::json state;
  a->save_state(tensors, state);
  auto b = make(8);
  b->load_state(tensors, state, "ck");
  EXPECT_EQ(b->rounds(), 2);
  EXPECT_EQ(b->total_steps(), a->total_steps());
  for (int i = 0; i < 2; ++i) {
    const GailRound ra = a->round(), rb = b->round();
    EXPECT_EQ(ra.accuracy.expert, rb.accuracy.expert);
    EXPECT_EQ(ra.accuracy.generator, rb.accuracy.generator);
    EXPECT_EQ(ra.discriminator.loss, rb.discriminator.loss);
    EXPECT_EQ(ra.policy_reward_mean, rb.policy_reward_mean);
  }
  Vec pa, pb;
  a->generator().policy().get_params(pa);
  b->generator().policy().get_params(pb);
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(a->discriminator().net().params(), b->discriminator().net().params());
  EXPECT_EQ(a->discriminator().obs_rms().var(), b->discriminator().obs_rms().var());
  tensors.erase("gail/discriminator/net");
  const std::string m = message_of([&] { make(3)->load_state(tensors, state, "ck.safetensors"); });
  EXPECT_NE(m.find("ck.safetensors"), std::string::npos) << m;
}

TEST(Gail, BadSettingsAndDataAreRefused) {
  GailConfig c = small_gail();
  c.d_steps = 0;
  auto env = make_env("CartPole-v1");
  ExpertData x = expert_data(cartpole_demos(1, 0), *env, "demos");
  const std::string m = message_of([&] { Gail g(make_env("CartPole-v1"), x, c, 1); });
  EXPECT_NE(m.find("d_steps"), std::string::npos) << m;
  ExpertData wrong = x;
  wrong.obs.conservativeResize(3, Eigen::NoChange);
  const std::string m2 =
      message_of([&] { Gail g(make_env("CartPole-v1"), wrong, small_gail(), 1); });
  EXPECT_NE(m2.find("CartPole-v1 expects 4"), std::string::npos) << m2;
}

// GAIL alone (no feedback) from the shipped optimal demonstrations, the full 200k-step budget:
// the median over seeds 0-2 of the generator's final evaluation (its most likely action, 10
// episodes) reaches 90 % of the demonstrations' return — the final policy, not the best of
// many evaluations.
TEST(GailLearns, MedianFinalEvaluationOfThreeSeedsReaches90PercentOfTheDemonstrations) {
  auto probe = make_env("CartPole-v1");
  const ExpertData x =
      expert_data(testing::shipped_demos("CartPole-v1", "optimal"), *probe, "demos");
  const double target = 0.9 * x.return_mean;
  std::vector<double> finals;
  for (uint64_t seed : {0, 1, 2}) {
    GailConfig c;
    c.total_steps = 200'000;
    Gail gail(make_env("CartPole-v1"), x, c, seed);
    gail.run([](const GailRound&) { return true; });
    EXPECT_LE(gail.total_steps(), 200'000 + 3 * 1024);
    finals.push_back(testing::evaluate_mode(gail.generator().policy(), "CartPole-v1", 10));
  }
  std::vector<double> sorted = finals;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_GE(sorted[1], target) << "final evaluations of seeds 0-2: " << finals[0] << ", "
                               << finals[1] << ", " << finals[2] << "; target " << target;
}

}  // namespace
}  // namespace gairl
