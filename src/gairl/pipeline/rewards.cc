// c_gairl = c_gail + α·H.
#include "gairl/pipeline/rewards.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"

namespace gairl {

GairlReward::GairlReward(const RewardModel& c_gail, const RewardModel& h, double alpha)
    : c_gail_(c_gail), h_(h), alpha_(0) {
  set_alpha(alpha);
}

void GairlReward::set_alpha(double alpha) {
  if (!(alpha >= 0) || !std::isfinite(alpha))
    throw ConfigError(fmt::format("c_gairl: alpha must be >= 0 and finite (got {})", alpha));
  alpha_ = alpha;
}

void GairlReward::reward(const RewardBatch& batch, Vec& out) const {
  c_gail_.reward(batch, out);
  if (alpha_ == 0) return;
  h_.reward(batch, h_out_);
  out += static_cast<float>(alpha_) * h_out_;
}

std::string GairlReward::name() const { return fmt::format("c_gail+{}*H", alpha_); }

}  // namespace gairl
