// Nominal floating-point work of one learner update, from the network shapes alone, so that a
// benchmark can print achieved GFLOP/s and its ratio to the GEMM peak (`gairl bench rl`, `gairl
// bench gail`). Counted: 2 FLOP per weight multiply-add; a forward pass over a batch is
// batch · Σ in·out multiply-adds (mlp_macs per sample), a backward pass twice that (weight and
// input gradients; the first layer's input gradient is not computed, so this overstates the
// work slightly, as nn/bench_cases.h says), an input-gradient-only pass once that. Biases,
// activations, losses, optimiser steps and target-network averaging are not counted.
#pragma once

#include <cstdint>
#include <vector>

namespace gairl {

struct TrpoWork;

// Multiply-adds of one sample through in → hidden[0] → … → out.
double mlp_macs(int in, const std::vector<int>& hidden, int out);
// The same for a network of these widths, input first (Mlp::sizes()).
double mlp_macs(const std::vector<int>& sizes);

// One DQN gradient step (rl/dqn.cc): the target net's forward on s' (and the online net's when
// double DQN), the online forward on s and its backward: batch · q_macs · (4 [+ 1]) · 2.
double dqn_update_flops(int batch, double q_macs, bool double_dqn);

// One TD3 gradient step (rl/td3.cc), averaged over policy_delay: the critic update (target
// actor forward on s', two target critics and two critics forward, the two critics' backward:
// actor + 8 · critic) and, every policy_delay-th step, the actor update (actor forward, critic 1
// forward and input gradient, actor backward: 3 · actor + 2 · critic); times batch · 2.
double td3_update_flops(int batch, double actor_macs, double critic_macs, int policy_delay);

// TRPO's updates (rl/trpo.cc) as Trpo::work() counted them while they ran, the policy p and the
// value net v multiply-adds per sample: per batch sample, its collection (the policy's forward,
// p), V on s and s' (2·v), the old policy's forward (p) and the surrogate gradient's backward
// (2·p); per sample of each Fisher-vector product a jvp and a backward (2·p + 2·p: the jvp's first
// layer, which has no input tangent, is counted twice like the backward's); per sample of each
// line-search try a forward (p); per value-fit sample V's forward and backward (3·v); times 2.
// The reward model's work is not in it.
double trpo_work_flops(const TrpoWork& work, double policy_macs, double value_macs);

// An achieved rate: `flop` in `seconds` as GFLOP/s, and its ratio to a peak measured in the same
// run (nn/bench_cases.h's measure_gemm_peak_gflops; ratio 0 when the peak is 0).
struct FlopRate {
  double gflops = 0, peak_gflops = 0, peak_ratio = 0;
};
FlopRate flop_rate(double flop, double seconds, double peak_gflops);

// A GAIL round's discriminator work (imitation/gail.cc), d multiply-adds per pair: d_steps
// updates on batch / d_steps generator and as many expert pairs each (forward and backward, 3·d
// per pair), the accuracies' forward on the round's first batch and on all `expert_pairs`, and
// c_gail's forward on each of the g_steps batches TRPO updates on (d per pair); times 2.
double gail_discriminator_round_flops(int batch, int d_steps, int g_steps, int64_t expert_pairs,
                                      double d_macs);

}  // namespace gairl
