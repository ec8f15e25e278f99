// The nominal FLOP counts of update_flops.h.
#include "gairl/rl/update_flops.h"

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

double dqn_update_flops(int batch, double q_macs, bool double_dqn) {
  return 2.0 * batch * q_macs * (double_dqn ? 5.0 : 4.0);
}

double td3_update_flops(int batch, double actor_macs, double critic_macs, int policy_delay) {
  const double critic = actor_macs + 8.0 * critic_macs;
  const double actor = 3.0 * actor_macs + 2.0 * critic_macs;
  return 2.0 * batch * (critic + actor / policy_delay);
}

}  // namespace gairl
