// StochasticPolicy ↔ saved Policy (policy.h). Kept apart from stochastic_policy.cc so that code
// which never saves links without the policy-folder writer.
#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl {

Policy StochasticPolicy::to_policy(const std::string& algo, const std::string& env_id) const {
  Policy p(kind_, net_, obs_space_, act_space_, algo, env_id);
  if (!discrete()) p.log_std = log_std_;
  if (normalize_obs_) p.obs_normalizer = obs_rms_.as_pair();
  return p;
}

StochasticPolicy StochasticPolicy::from_policy(const Policy& p) {
  if (p.kind() != PolicyKind::kCategorical && p.kind() != PolicyKind::kGaussian)
    throw ConfigError(fmt::format("policy of {} is {}, expected a categorical or Gaussian policy",
                                  p.algo(), policy_kind_name(p.kind())));
  StochasticPolicy s;
  s.kind_ = p.kind();
  s.obs_space_ = p.observation_space();
  s.act_space_ = p.action_space();
  s.net_ = p.net();
  if (p.kind() == PolicyKind::kGaussian) {
    if (p.log_std.size() != p.net().output_size())
      throw ShapeError(fmt::format("Gaussian policy: log_std has {} values, the network outputs {}",
                                   p.log_std.size(), p.net().output_size()));
    s.log_std_ = p.log_std;
  }
  s.normalize_obs_ = p.obs_normalizer.has_value();
  s.obs_rms_ = RunningMeanStd(s.obs_space_.flat_dim());
  if (p.obs_normalizer) s.obs_rms_.set(p.obs_normalizer->first, p.obs_normalizer->second, 1.0);
  s.x_.resize(s.obs_dim());
  return s;
}

}  // namespace gairl
