// The demonstrations a GAIRL run starts from: a dataset folder (data/demos/<env>/<quality>) or,
// for CartPole-v1 when none is given, built-in ones from hand-written controllers.
#pragma once

#include <cstdint>
#include <string>

#include "gairl/imitation/dataset.h"

namespace gairl {

class Env;

// CartPole-v1 only (ConfigError otherwise). "optimal": the linear state-feedback controller of
// imitation/controller_demos.h (500 every episode). "suboptimal": the same controller with the
// action drawn at random at 40 % of the steps (a fixed seeded Rng), so episodes usually fall
// early — a demonstrator a learner can beat.
Dataset builtin_demos(const std::string& env_id, const std::string& quality, int episodes,
                      uint64_t seed);

// The first `episodes` episodes (0: all) of the dataset folder at `path` (a relative path not
// found is looked up among the data files), checked against `env`.
Dataset read_demos(const std::string& path, const Env& env, int episodes);

}  // namespace gairl
