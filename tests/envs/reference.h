// Test helpers: load the Gymnasium reference rollouts (tests/data/reference/gymnasium/) and check a
// task against every step of every recorded episode.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/space.h"
#include "gairl/envs/env.h"

namespace gairl::testing {

inline nlohmann::json load_gymnasium_reference(const std::string& id) {
  const std::string path = std::string(GAIRL_TEST_DATA_DIR) + "/reference/gymnasium/" + id + ".json";
  std::ifstream in(path);
  if (!in) ADD_FAILURE() << "cannot open reference rollouts " << path;
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// Starts `env` from each recorded episode's initial state and applies its actions: observations
// must agree to `obs_tol`, rewards and terminated/truncated flags exactly, and the episode must
// end exactly where the recording does. `check` receives the number of steps compared and the
// largest observation difference seen.
struct ReferenceCheck {
  int steps = 0;
  double max_obs_diff = 0;
};
inline void expect_reproduces_reference(Env& env, const nlohmann::json& doc, double obs_tol,
                                        ReferenceCheck* check) {
  *check = ReferenceCheck();
  const auto& episodes = doc.at("episodes");
  EXPECT_FALSE(episodes.empty());
  for (size_t e = 0; e < episodes.size(); ++e) {
    const auto& ep = episodes[e];
    SCOPED_TRACE("episode " + std::to_string(e) + " (seed " + ep.at("seed").dump() + ", " +
                 ep.at("policy").get<std::string>() + ")");
    Vec obs = env.reset_replay(ep);
    const auto& reset_obs = ep.at("reset_obs");
    for (int i = 0; i < obs.size(); ++i)
      EXPECT_NEAR(obs(i), reset_obs[i].get<double>(), obs_tol) << "reset_obs[" << i << "]";
    const auto& actions = ep.at("actions");
    const size_t n = actions.size();
    EXPECT_EQ(n, ep.at("length").get<size_t>());
    for (size_t k = 0; k < n; ++k) {
      Action a = actions[k].is_array()
                     ? Action::box(Eigen::Map<const Eigen::VectorXd>(
                                       actions[k].get<std::vector<double>>().data(),
                                       static_cast<Eigen::Index>(actions[k].size()))
                                       .cast<float>())
                     : Action::discrete(actions[k].get<int>());
      StepResult r = env.step(a);
      const auto& want = ep.at("obs")[k];
      ASSERT_EQ(static_cast<size_t>(r.obs.size()), want.size()) << "step " << k;
      for (int i = 0; i < r.obs.size(); ++i) {
        ASSERT_NEAR(r.obs(i), want[i].get<double>(), obs_tol)
            << "step " << k << " obs[" << i << "]";
        check->max_obs_diff =
            std::max(check->max_obs_diff, std::abs(r.obs(i) - want[i].get<double>()));
      }
      ASSERT_EQ(r.reward, ep.at("rewards")[k].get<double>()) << "step " << k;
      ASSERT_EQ(r.terminated, ep.at("terminated")[k].get<bool>()) << "step " << k;
      ASSERT_EQ(r.truncated, ep.at("truncated")[k].get<bool>()) << "step " << k;
      ASSERT_EQ(env.episode_over(), k + 1 == n) << "step " << k;
      ++check->steps;
    }
  }
}

}  // namespace gairl::testing
