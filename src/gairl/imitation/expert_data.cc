// Checking demonstrations against the environment and flattening them into pairs.
#include "gairl/imitation/expert_data.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"

namespace gairl {

void ExpertData::sample(int B, Rng& rng, Mat& obs_out, Mat& actions_out) const {
  obs_out.resize(obs.rows(), B);
  actions_out.resize(actions.rows(), B);
  for (int j = 0; j < B; ++j) {
    const int i = rng.integer(size());
    obs_out.col(j) = obs.col(i);
    actions_out.col(j) = actions.col(i);
  }
}

ExpertData expert_data(const Dataset& d, const Env& env, const std::string& source) {
  const Space& os = env.observation_space();
  const Space& as = env.action_space();
  const std::string& id = env.id();
  auto fail = [&](const std::string& what) { throw ConfigError(source + ": " + what); };
  if (!d.info.env_id.empty() && d.info.env_id != id)
    fail(fmt::format("demonstrations recorded on {}, not {}", d.info.env_id, id));
  if (!(d.info.observation_space == os))
    fail(fmt::format("observation space is {}, {} has {}", d.info.observation_space.describe(), id,
                     os.describe()));
  if (!(d.info.action_space == as))
    fail(fmt::format("action space is {}, {} has {}", d.info.action_space.describe(), id,
                     as.describe()));
  int64_t total = 0;
  for (const Episode& e : d.episodes) total += e.steps();
  if (total == 0) fail("the demonstrations hold no steps");

  ExpertData x;
  x.obs.resize(os.flat_dim(), total);
  x.actions.setZero(as.flat_dim(), total);
  if (as.is_discrete())
    x.action_index.resize(total);
  else
    x.raw_actions.resize(as.dim(), total);
  const int act_rows = as.is_discrete() ? 1 : as.dim();
  int64_t col = 0;
  double return_sum = 0;
  for (size_t ei = 0; ei < d.episodes.size(); ++ei) {
    const Episode& e = d.episodes[ei];
    const int T = e.steps();
    if (T == 0) continue;
    if (e.observations.rows() != os.flat_dim())
      fail(fmt::format("episode {}: observation has {} values, {} expects {}", ei,
                       e.observations.rows(), id, os.flat_dim()));
    if (e.observations.cols() != T + 1)
      fail(fmt::format("episode {}: {} observations for {} steps, expected {}", ei,
                       e.observations.cols(), T, T + 1));
    if (e.actions.rows() != act_rows || e.actions.cols() != T)
      fail(fmt::format("episode {}: actions are {}x{}, {} expects {}x{} ({})", ei, e.actions.rows(),
                       e.actions.cols(), id, act_rows, T, as.describe()));
    if (!e.observations.leftCols(T).allFinite() || !e.actions.allFinite())
      fail(fmt::format("episode {}: non-finite observation or action", ei));
    double ret = 0;
    for (double r : e.rewards) ret += r;
    return_sum += ret;
    ++x.episodes;
    for (int t = 0; t < T; ++t, ++col) {
      x.obs.col(col) = e.observations.col(t);
      if (as.is_discrete()) {
        const float v = e.actions(0, t);
        const int a = static_cast<int>(v);
        if (static_cast<float>(a) != v || a < 0 || a >= as.n())
          fail(fmt::format("episode {} step {}: action {} is outside {} of {}", ei, t, v,
                           as.describe(), id));
        x.action_index[col] = a;
        x.actions(a, col) = 1.0f;
      } else {
        x.raw_actions.col(col) = e.actions.col(t);
        x.actions.col(col) = e.actions.col(t).cwiseMax(as.low()).cwiseMin(as.high());
      }
    }
  }
  x.return_mean = x.episodes ? return_sum / x.episodes : 0.0;
  return x;
}

}  // namespace gairl
