// The rewards GAIRL's agents optimise (paper, Eq. 6): c_gairl = c_gail + α·H, composed of the
// discriminator's c_gail and the human reward net's H; the two ablations use either part alone
// (DQND/TD3D: c_gail only, DQNH/TD3H: H only), which are the component models themselves.
#pragma once

#include <string>

#include "gairl/rl/reward_model.h"

namespace gairl {

// c_gairl(s, a) = c_gail(s, a) + α·H(s, a). Both parts are views; they must outlive this model.
// α = 0 gives c_gail exactly. ConfigError for a negative or non-finite α.
class GairlReward : public RewardModel {
 public:
  GairlReward(const RewardModel& c_gail, const RewardModel& h, double alpha);
  void reward(const RewardBatch& batch, Vec& out) const override;
  std::string name() const override;  // "c_gail+1*H"
  double alpha() const { return alpha_; }
  void set_alpha(double alpha);

 private:
  const RewardModel& c_gail_;
  const RewardModel& h_;
  double alpha_;
  mutable Vec h_out_;
};

}  // namespace gairl
