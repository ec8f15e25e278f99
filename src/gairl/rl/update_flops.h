// Nominal floating-point work of one learner update, from the network shapes alone, so that a
// benchmark can print achieved GFLOP/s and its ratio to the GEMM peak (`gairl bench rl`, `gairl
// bench gail`). Counted: 2 FLOP per weight multiply-add; a forward pass over a batch is
// batch · Σ in·out multiply-adds (mlp_macs per sample), a backward pass twice that (weight and
// input gradients; the first layer's input gradient is not computed, so this overstates the
// work slightly, as nn/bench_cases.h says), an input-gradient-only pass once that. Biases,
// activations, losses, optimiser steps and target-network averaging are not counted.
#pragma once

#include <vector>

namespace gairl {

// Multiply-adds of one sample through in → hidden[0] → … → out.
double mlp_macs(int in, const std::vector<int>& hidden, int out);

// One DQN gradient step (rl/dqn.cc): the target net's forward on s' (and the online net's when
// double DQN), the online forward on s and its backward: batch · q_macs · (4 [+ 1]) · 2.
double dqn_update_flops(int batch, double q_macs, bool double_dqn);

// One TD3 gradient step (rl/td3.cc), averaged over policy_delay: the critic update (target
// actor forward on s', two target critics and two critics forward, the two critics' backward:
// actor + 8 · critic) and, every policy_delay-th step, the actor update (actor forward, critic 1
// forward and input gradient, actor backward: 3 · actor + 2 · critic); times batch · 2.
double td3_update_flops(int batch, double actor_macs, double critic_macs, int policy_delay);

}  // namespace gairl
