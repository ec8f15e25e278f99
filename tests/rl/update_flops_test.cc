// The nominal FLOP counts of the benchmarks' peak ratios, on the shapes docs/performance.md
// quotes: rl-baselines3-zoo's CartPole DQN ([256, 256], batch 64) and the paper's TD3 on Hopper
// (2×100, batch 256, policy delay 2); GAIL's TRPO and discriminator on CartPole (2×100 tanh
// nets, batch 1024, 10 CG iterations, value fit 5 epochs of 64).
#include "gairl/rl/update_flops.h"

#include <gtest/gtest.h>

#include "gairl/rl/trpo.h"

namespace gairl {
namespace {

TEST(UpdateFlops, MlpMultiplyAddsAreTheWeightCount) {
  EXPECT_DOUBLE_EQ(mlp_macs(4, {256, 256}, 2), 4 * 256 + 256 * 256 + 256 * 2);
  EXPECT_DOUBLE_EQ(mlp_macs(3, {}, 1), 3);
  EXPECT_DOUBLE_EQ(mlp_macs(std::vector<int>{4, 256, 256, 2}), mlp_macs(4, {256, 256}, 2));
  EXPECT_DOUBLE_EQ(mlp_macs(std::vector<int>{3, 1}), 3);
  EXPECT_DOUBLE_EQ(mlp_macs(std::vector<int>{3}), 0);
}

TEST(UpdateFlops, DqnZooCartPoleIs34MegaflopPerGradientStep) {
  const double q = mlp_macs(4, {256, 256}, 2);                             // 67,072
  EXPECT_DOUBLE_EQ(dqn_update_flops(64, q, false), 2.0 * 64 * 67072 * 4);  // 34.3 MFLOP
  EXPECT_DOUBLE_EQ(dqn_update_flops(64, q, true), 2.0 * 64 * 67072 * 5);
}

TEST(UpdateFlops, Td3HopperIs68MegaflopPerGradientStep) {
  const double actor = mlp_macs(11, {100, 100}, 3);       // 11,400
  const double critic = mlp_macs(11 + 3, {100, 100}, 1);  // 11,500
  // Critic: 11,400 + 8 · 11,500 = 103,400; actor every 2nd: (34,200 + 23,000) / 2 = 28,600.
  EXPECT_DOUBLE_EQ(td3_update_flops(256, actor, critic, 2), 2.0 * 256 * 132000);
  EXPECT_NEAR(td3_update_flops(256, actor, critic, 2) / 1e6, 67.584, 1e-9);
}

TEST(UpdateFlops, TrpoCountsWhatTheUpdatesDid) {
  const double p = mlp_macs(4, {100, 100}, 2);  // 10,600: CartPole's policy
  const double v = mlp_macs(4, {100, 100}, 1);  // 10,500: its value net
  // One update of 1,024 samples: 10 CG iterations + 1 product, 3 line-search tries, 5 epochs of
  // 16 minibatches of 64.
  TrpoWork w;
  w.updates = 1;
  w.samples = 1024;
  w.fisher_product_samples = 11 * 1024;
  w.line_search_samples = 3 * 1024;
  w.value_fit_samples = 5 * 1024;
  // Per sample: collect p, V twice 2v, old forward p, gradient 2p; 11 · 4p; 3 · p; 5 · 3v.
  const double macs = 1024 * ((4 * p + 2 * v) + 11 * 4 * p + 3 * p + 5 * 3 * v);
  EXPECT_DOUBLE_EQ(trpo_work_flops(w, p, v), 2 * macs);
  EXPECT_NEAR(trpo_work_flops(w, p, v) / 1e6, 1472.7168, 1e-6);  // ~1.47 GFLOP per update
  EXPECT_DOUBLE_EQ(trpo_work_flops(TrpoWork{}, p, v), 0);
  // Twice the work, twice the FLOP: nothing is counted per update.
  TrpoWork w2 = w;
  w2.updates = 2;
  w2.samples *= 2;
  w2.fisher_product_samples *= 2;
  w2.line_search_samples *= 2;
  w2.value_fit_samples *= 2;
  EXPECT_DOUBLE_EQ(trpo_work_flops(w2, p, v), 2 * trpo_work_flops(w, p, v));
}

TEST(UpdateFlops, GailDiscriminatorRound) {
  const double d = mlp_macs(4 + 2, {100, 100}, 1);  // 10,700: (s, one-hot a) → logit
  // d_steps 1: 1,024 generator + 1,024 expert pairs forward and backward; the accuracies on 1,024
  // and all 5,000 expert pairs; c_gail on 3 batches.
  EXPECT_DOUBLE_EQ(gail_discriminator_round_flops(1024, 1, 3, 5000, d),
                   2 * d * (2048 * 3 + (1024 + 5000) + 3 * 1024));
  // d_steps 3: three updates on 341 + 341 pairs (the remainder of the batch is not used).
  EXPECT_DOUBLE_EQ(gail_discriminator_round_flops(1024, 3, 1, 0, d),
                   2 * d * (3 * 682 * 3 + 1024 + 1024));
}

TEST(UpdateFlops, RateAgainstThePeak) {
  const FlopRate r = flop_rate(50e9, 2.0, 100.0);
  EXPECT_DOUBLE_EQ(r.gflops, 25.0);
  EXPECT_DOUBLE_EQ(r.peak_gflops, 100.0);
  EXPECT_DOUBLE_EQ(r.peak_ratio, 0.25);
  EXPECT_EQ(flop_rate(1e9, 1.0, 0).peak_ratio, 0.0);  // no peak measured
  EXPECT_EQ(flop_rate(1e9, 0.0, 10).gflops, 0.0);
}

}  // namespace
}  // namespace gairl
