// A trained policy as every agent saves it and `gairl eval` loads it: one network plus what is
// needed to turn observations into actions, stored as a policy folder
//   policy.json        {"format": "gairl-policy", "version": 1, "kind", "algo", "env_id",
//                       "observation_space", "action_space", "network": {sizes, hidden,
//                       output, output_scale}, "obs_normalizer": bool, "extra": {…}}
//   model.safetensors  the network as a PyTorch nn.Sequential ("0.weight", "0.bias", …), plus
//                      "log_std" (Gaussian), "obs_mean"/"obs_std" (when normalising)
// so that the folder alone, without other input, reproduces the agent. policy.json's "sha256"
// ({file: SHA-256 hex} of model.safetensors and the extra files) is checked at load.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "gairl/core/rng.h"
#include "gairl/core/space.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/tensor.h"

namespace gairl {

enum class PolicyKind {
  kQGreedy,        // DQN: network outputs Q(s,·); act = argmax
  kDeterministic,  // TD3: network outputs tanh-squashed a in [-1,1]; act = low + (a+1)/2·(high-low)
  kCategorical,    // TRPO/BC discrete: network outputs logits; act = argmax, sample ~ softmax
  kGaussian,       // TRPO/BC continuous: network outputs the mean; state-independent log_std
};
const char* policy_kind_name(
    PolicyKind k);  // "q_greedy", "deterministic", "categorical", "gaussian"

class Policy {
 public:
  Policy(PolicyKind kind, Mlp net, Space observation_space, Space action_space, std::string algo,
         std::string env_id);

  // The action the agent takes at evaluation: argmax / deterministic / mean. No allocation
  // beyond the returned Action.
  Action act(const Vec& obs) const;
  // An exploratory action: a categorical or Gaussian sample; the same as act() for the others.
  Action sample(const Vec& obs, Rng& rng) const;

  PolicyKind kind() const { return kind_; }
  const Mlp& net() const { return net_; }
  Mlp& net() { return net_; }
  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }
  const std::string& algo() const { return algo_; }
  const std::string& env_id() const { return env_id_; }

  // Gaussian only: log standard deviation per action dimension.
  Vec log_std;
  // Optional observation normalisation applied before the network: (obs - mean) / std.
  std::optional<std::pair<Vec, Vec>> obs_normalizer;
  // Free-form facts saved with the policy (training steps, evaluation return, quality …).
  nlohmann::json extra = nlohmann::json::object();

  // Writes the folder (created if needed). Writes to temporary names then renames, so an
  // existing policy is never left half-overwritten.
  void save(const std::filesystem::path& dir) const;
  // Also writes `extra_tensors` as DIR/`extra_file` (e.g. TD3's critic as "critic.safetensors",
  // names "q1.0.weight", …) and records the file in policy.json's extra["files"].
  void save(const std::filesystem::path& dir, const std::string& extra_file,
            const TensorMap& extra_tensors) const;
  // Throws IoError naming the file and the field at fault for a missing or malformed folder,
  // and naming the file with both digests when a file's SHA-256 differs from the one policy.json
  // records ("sha256", written by save(); optional except in shipped data, core/paths.h).
  static Policy load(const std::filesystem::path& dir);
  // The network input for an observation: obs, or (obs − mean) / std with a normaliser.
  const Vec& net_input(const Vec& obs) const;

 private:
  PolicyKind kind_;
  Mlp net_;
  Space obs_space_, act_space_;
  std::string algo_, env_id_;
  mutable Vec norm_buf_;  // normalised observation (act() allocates nothing else)
};

// (Re)writes policy.json's "sha256" from the folder's files as they are now (scripts/
// write-digests.sh, for shipped folders); IoError naming the file for a folder that is not one.
void write_policy_digests(const std::filesystem::path& dir);

// (Parameters as tensors: mlp_to_tensors / mlp_from_tensors in nn/safetensors.h.)
// {"sizes", "hidden", "output", "output_scale", "torch"}: the shape part of policy.json.
nlohmann::json mlp_shape_json(const Mlp& net);
// The inverse (IoError naming `source` and the field); `what` prefixes the field names.
MlpConfig mlp_shape_from_json(const nlohmann::json& j, const std::string& source,
                              const std::string& what = "network");

}  // namespace gairl
