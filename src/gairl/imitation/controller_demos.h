// Demonstrations from a hand-written CartPole-v1 controller — a linear state-feedback push that
// keeps the pole up and the cart near the centre for all 500 steps — for tests and the GAIL
// benchmark when no shipped dataset is at hand.
#pragma once

#include <cstdint>
#include <functional>

#include "gairl/core/types.h"
#include "gairl/envs/env.h"
#include "gairl/imitation/dataset.h"

namespace gairl {

// Push right (1) when the pole leans or falls to the right, corrected for the cart's drift:
// u = x + 1.5·ẋ + 18·θ + 3·θ̇ > 0 (signs as a linear-quadratic regulator's for this system).
int cartpole_controller_action(const Vec& obs);

// `episodes` episodes of the controller on CartPole-v1, episode e reset with seed + e, with
// DatasetInfo filled for the env (id, time limit, spaces) and dataset_id
// "gairl/CartPole-v1/controller-v0".
Dataset cartpole_controller_demos(int episodes, uint64_t seed);

// Appends `episodes` episodes of `env` (Discrete actions) played by `choose(obs)` to d.episodes,
// episode e reset with seed + e. What both the controller's and the built-in suboptimal
// demonstrations record.
void record_discrete_episodes(Env& env, int episodes, uint64_t seed,
                              const std::function<int(const Vec&)>& choose, Dataset& d);

}  // namespace gairl
