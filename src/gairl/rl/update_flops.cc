// The nominal FLOP counts of update_flops.h.
#include "gairl/rl/update_flops.h"

#include "gairl/rl/trpo.h"

namespace gairl {

double mlp_macs(int in, const std::vector<int>& hidden, int out) {
  double macs = 0;
  int prev = in;
  for (int h : hidden) {
    macs += static_cast<double>(prev) * h;
    prev = h;
  }
  return macs + static_cast<double>(prev) * out;
}

double mlp_macs(const std::vector<int>& sizes) {
  if (sizes.size() < 2) return 0;
  return mlp_macs(sizes.front(), std::vector<int>(sizes.begin() + 1, sizes.end() - 1),
                  sizes.back());
}

double dqn_update_flops(int batch, double q_macs, bool double_dqn) {
  return 2.0 * batch * q_macs * (double_dqn ? 5.0 : 4.0);
}

double td3_update_flops(int batch, double actor_macs, double critic_macs, int policy_delay) {
  const double critic = actor_macs + 8.0 * critic_macs;
  const double actor = 3.0 * actor_macs + 2.0 * critic_macs;
  return 2.0 * batch * (critic + actor / policy_delay);
}

double trpo_work_flops(const TrpoWork& w, double policy_macs, double value_macs) {
  const double p = policy_macs, v = value_macs;
  const double per_batch_sample = p + 2 * v + p + 2 * p;
  return 2.0 * (static_cast<double>(w.samples) * per_batch_sample +
                static_cast<double>(w.fisher_product_samples) * 4 * p +
                static_cast<double>(w.line_search_samples) * p +
                static_cast<double>(w.value_fit_samples) * 3 * v);
}

FlopRate flop_rate(double flop, double seconds, double peak_gflops) {
  FlopRate r;
  r.gflops = seconds > 0 ? flop / seconds / 1e9 : 0.0;
  r.peak_gflops = peak_gflops;
  r.peak_ratio = peak_gflops > 0 ? r.gflops / peak_gflops : 0.0;
  return r;
}

double gail_discriminator_round_flops(int batch, int d_steps, int g_steps, int64_t expert_pairs,
                                      double d_macs) {
  const double updates = static_cast<double>(d_steps) * 2.0 * (batch / d_steps) * 3.0;
  const double accuracy = static_cast<double>(batch) + static_cast<double>(expert_pairs);
  const double rewards = static_cast<double>(g_steps) * batch;
  return 2.0 * d_macs * (updates + accuracy + rewards);
}

}  // namespace gairl
