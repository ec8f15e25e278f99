// Small helpers the learners share for checkpoint state: networks as flat parameter tensors and
// checked reads of JSON fields, each failure an IoError naming the checkpoint and the entry.
#pragma once

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/tensor.h"
#include "gairl/rl/running_mean_std.h"

namespace gairl {

// t[name] = the network's flat parameters (F32 [num_params]).
void save_net(TensorMap& t, const std::string& name, const Mlp& net);
// Restores them into a network of the same shape.
void load_net(const TensorMap& t, const std::string& name, Mlp& net, const std::string& source);
// t[name/mean], t[name/var] (F64 [dim]) and t[name/count] (F64 [1]): the statistics exactly.
void save_rms(TensorMap& t, const std::string& name, const RunningMeanStd& rms);
// Restores them into statistics of the same dimension.
void load_rms(const TensorMap& t, const std::string& name, RunningMeanStd& rms,
              const std::string& source);
// The unfinished episode a learner's checkpoint holds, rebuilt on `env`: its RNG is set to
// `episode_rng_state` (as it was before the episode's reset), the env is reset and `actions`
// (F32 [steps, flat_dim], Space::encode of what was sent to the env) are stepped again. IoError
// naming `source`, `name` and the state entry `steps_name` when the tensor is not
// [expected_steps, flat_dim] (checked before the env is touched); InvalidState when the replay ends
// the episode or does not reach `saved_obs` (a non-deterministic env, or a checkpoint from another
// build). Returns the actions.
std::vector<float> replay_unfinished_episode(Env& env, const std::string& episode_rng_state,
                                             const Tensor& actions, const std::string& name,
                                             const std::string& steps_name, int64_t expected_steps,
                                             const Vec& saved_obs, const std::string& source);
// A typed entry of a saved JSON state.
template <class T>
T json_field(const nlohmann::json& j, const std::string& key, const std::string& source) {
  auto it = j.find(key);
  if (it == j.end()) throw IoError(fmt::format("{}: state entry '{}' is missing", source, key));
  try {
    return it->template get<T>();
  } catch (const nlohmann::json::exception&) {
    throw IoError(
        fmt::format("{}: state entry '{}' has the wrong type ({})", source, key, it->dump()));
  }
}

}  // namespace gairl
