// The nominal FLOP counts of the benchmarks' peak ratios, on the shapes docs/performance.md
// quotes: rl-baselines3-zoo's CartPole DQN ([256, 256], batch 64) and the paper's TD3 on Hopper
// (2×100, batch 256, policy delay 2).
#include "gairl/rl/update_flops.h"

#include <gtest/gtest.h>

namespace gairl {
namespace {

TEST(UpdateFlops, MlpMultiplyAddsAreTheWeightCount) {
  EXPECT_DOUBLE_EQ(mlp_macs(4, {256, 256}, 2), 4 * 256 + 256 * 256 + 256 * 2);
  EXPECT_DOUBLE_EQ(mlp_macs(3, {}, 1), 3);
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

}  // namespace
}  // namespace gairl
