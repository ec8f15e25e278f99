// Checkpoint state of the TRPO learner and its networks (Trpo, StochasticPolicy, ValueFunction).
#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/gae.h"
#include "gairl/rl/stochastic_policy.h"
#include "gairl/rl/trpo.h"

namespace gairl {

void ValueFunction::save_state(TensorMap& t, const std::string& prefix) const {
  save_net(t, prefix + "net", net_);
  adam_.save_state(t, prefix + "adam/");
}

void ValueFunction::load_state(const TensorMap& t, const std::string& prefix,
                               const std::string& source) {
  load_net(t, prefix + "net", net_, source);
  adam_.load_state(t, prefix + "adam/", source);
}

void StochasticPolicy::save_state(TensorMap& t, const std::string& prefix) const {
  save_net(t, prefix + "net", net_);
  t[prefix + "log_std"] = Tensor::from_vec(log_std_);
  if (normalize_obs_) save_rms(t, prefix + "obs_rms", obs_rms_);
}

void StochasticPolicy::load_state(const TensorMap& t, const std::string& prefix,
                                  const std::string& source) {
  load_net(t, prefix + "net", net_, source);
  const Tensor& ls = tensor_at(t, prefix + "log_std", source);
  ls.expect(DType::kF32, {log_std_.size()}, fmt::format("{}: {}log_std", source, prefix));
  log_std_ = ls.to_vec();
  if (normalize_obs_) load_rms(t, prefix + "obs_rms", obs_rms_, source);
}

void Trpo::save_state(TensorMap& t, nlohmann::json& state) const {
  pi_.save_state(t, "trpo/policy/");
  vf_.save_state(t, "trpo/value/");
  const int64_t n = static_cast<int64_t>(episodes_.size());
  std::vector<int64_t> ends, lengths;
  std::vector<double> returns;
  ends.reserve(episodes_.size());
  lengths.reserve(episodes_.size());
  returns.reserve(episodes_.size());
  for (const TrpoEpisode& e : episodes_) {
    ends.push_back(e.end_step);
    lengths.push_back(e.length);
    returns.push_back(e.env_return);
  }
  t["trpo/episodes/end_step"] = Tensor::i64({n}, ends.data());
  t["trpo/episodes/length"] = Tensor::i64({n}, lengths.data());
  t["trpo/episodes/return"] = Tensor::f64({n}, returns.data());
  const int64_t width = env_->action_space().flat_dim();
  t["trpo/episode_actions"] = Tensor::f32(
      {static_cast<int64_t>(episode_actions_.size()) / width, width}, episode_actions_.data());
  t["trpo/obs"] = Tensor::from_vec(obs_);
  state = {{"env_id", env_->id()},
           {"rng_state", rng_.state()},
           {"episode_rng_state", episode_rng_.state()},
           {"episode", episode_},
           {"episode_step", episode_step_},
           {"episode_return", episode_return_},
           {"total_steps", total_steps_},
           {"updates", updates_}};
}

void Trpo::load_state(const TensorMap& t, const nlohmann::json& state, const std::string& source) {
  if (batch_fresh_) throw InvalidState("Trpo::load_state: a collected batch waits for its update");
  const std::string env_id = json_field<std::string>(state, "env_id", source);
  if (env_id != env_->id())
    throw IoError(
        fmt::format("{}: TRPO state was written for {}, not {}", source, env_id, env_->id()));
  // Every entry is read and checked before anything changes (the networks check their own
  // tensors as they load; the replay checks the actions' shape before it touches the env).
  const std::string rng_state = json_field<std::string>(state, "rng_state", source);
  const std::string episode_rng_state = json_field<std::string>(state, "episode_rng_state", source);
  const int episode = json_field<int>(state, "episode", source);
  const int episode_step = json_field<int>(state, "episode_step", source);
  const double episode_return = json_field<double>(state, "episode_return", source);
  const int64_t total_steps = json_field<int64_t>(state, "total_steps", source);
  const int64_t updates = json_field<int64_t>(state, "updates", source);
  const std::vector<int64_t> ends = tensor_at(t, "trpo/episodes/end_step", source).to_i64(source);
  const std::vector<int64_t> lengths = tensor_at(t, "trpo/episodes/length", source).to_i64(source);
  const std::vector<double> returns = tensor_at(t, "trpo/episodes/return", source).to_f64(source);
  if (lengths.size() != ends.size() || returns.size() != ends.size())
    throw IoError(fmt::format("{}: trpo/episodes/* have {}, {} and {} entries", source, ends.size(),
                              lengths.size(), returns.size()));
  std::vector<TrpoEpisode> episodes;
  episodes.reserve(ends.size());
  for (size_t i = 0; i < ends.size(); ++i)
    episodes.push_back(TrpoEpisode{ends[i], static_cast<int>(lengths[i]), returns[i]});
  const Vec saved = tensor_at(t, "trpo/obs", source).to_vec(source + ": trpo/obs");
  // Replay the unfinished episode from its env RNG: the same actions give the same state.
  std::vector<float> actions = replay_unfinished_episode(
      *env_, episode_rng_state, tensor_at(t, "trpo/episode_actions", source),
      "trpo/episode_actions", "episode_step", episode_step, saved, source);
  pi_.load_state(t, "trpo/policy/", source);
  vf_.load_state(t, "trpo/value/", source);
  rng_.set_state(rng_state);
  episode_rng_.set_state(episode_rng_state);  // before the episode's reset, as saved
  episode_actions_ = std::move(actions);
  obs_ = saved;
  episodes_ = std::move(episodes);
  episode_ = episode;
  episode_step_ = episode_step;
  episode_return_ = episode_return;
  total_steps_ = total_steps;
  updates_ = updates;
}

}  // namespace gairl
