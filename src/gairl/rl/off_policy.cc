// The shared off-policy loop: collection phases, training phases, evaluations, checkpoint state.
#include "gairl/rl/off_policy.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/envs/env.h"
#include "gairl/nn/optim.h"
#include "gairl/rl/agent_state.h"

namespace gairl {

void OffPolicyConfig::validate(const SettingsContext& c) const {
  c.require(total_steps >= 1, "total_steps", ">= 1", total_steps);
  c.require(learning_starts >= 0, "learning_starts", ">= 0", learning_starts);
  c.require(train_freq >= 1, "train_freq", ">= 1", train_freq);
  c.require(gradient_steps >= -1, "gradient_steps", ">= 0, or -1 for one per step collected",
            gradient_steps);
  c.require(eval_freq >= 0, "eval_freq", ">= 0", eval_freq);
  c.require(eval_episodes >= 1, "eval_episodes", ">= 1", eval_episodes);
  c.require(eval_seed >= 0, "eval_seed", ">= 0", eval_seed);
  c.require(recent_episodes >= 1, "recent_episodes", ">= 1", recent_episodes);
}

OffPolicyLoop::OffPolicyLoop(const OffPolicyConfig& config, OffPolicyAgent& agent, Env& env,
                             Env& eval_env, const RewardModel& reward, ReplayBuffer& buffer,
                             Rng& rng)
    : config_(config),
      agent_(agent),
      env_(env),
      eval_env_(eval_env),
      reward_(reward),
      buffer_(buffer),
      rng_(rng),
      act_space_(env.action_space()) {
  validate_settings(config_, SettingsContext{"off-policy loop", "loop"});
  if (buffer.obs_dim() != env.observation_space().flat_dim() ||
      buffer.act_dim() != act_space_.flat_dim())
    throw ConfigError(fmt::format(
        "replay buffer holds {}-value observations and {}-value actions; {} has {} and {}",
        buffer.obs_dim(), buffer.act_dim(), env.id(), env.observation_space().flat_dim(),
        act_space_.flat_dim()));
  if (!(eval_env.observation_space() == env.observation_space()) ||
      !(eval_env.action_space() == act_space_))
    throw ConfigError(
        fmt::format("evaluation environment {} does not match training environment {}",
                    eval_env.id(), env.id()));
  flat_.resize(act_space_.flat_dim());
  next_eval_ = config_.eval_freq;
}

void OffPolicyLoop::add_observer(LoopObserver* observer) { observers_.push_back(observer); }

void OffPolicyLoop::begin(uint64_t env_seed) {
  env_.rng().reseed(env_seed);  // then reset(): the same as Gymnasium's reset(seed=env_seed)
  start_episode();
  begun_ = true;
}

void OffPolicyLoop::start_episode() {
  episode_rng_state_ = env_.rng().state();
  episode_actions_.clear();
  obs_ = env_.reset();
  episode_return_ = 0;
  episode_length_ = 0;
}

double OffPolicyLoop::recent_return() const {
  if (recent_.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double r : recent_) s += r;
  return s / static_cast<double>(recent_.size());
}

Action OffPolicyLoop::random_action() {
  if (act_space_.is_discrete()) return Action::discrete(rng_.integer(act_space_.n()));
  Vec a(act_space_.dim());
  for (int i = 0; i < a.size(); ++i)
    a[i] = static_cast<float>(rng_.uniform(act_space_.low()[i], act_space_.high()[i]));
  return Action::box(std::move(a));
}

void OffPolicyLoop::collect_step() {
  const bool random = env_steps_ < config_.learning_starts;
  const Action action = random ? random_action() : agent_.explore(obs_, rng_);
  act_space_.encode(action, flat_.data());
  StepResult r = env_.step(action);
  episode_actions_.insert(episode_actions_.end(), flat_.data(), flat_.data() + flat_.size());
  buffer_.add(obs_, flat_.data(), r.reward, r.obs, r.terminated, r.truncated);
  ++env_steps_;
  episode_return_ += r.reward;
  agent_.on_env_step(env_steps_, config_.total_steps);
  const StepEvent e{env_steps_, episodes_, episode_length_, obs_,        action, flat_,
                    r.reward,   r.obs,     r.terminated,    r.truncated, random};
  for (LoopObserver* o : observers_) o->on_step(*this, e);
  ++episode_length_;
  if (r.terminated || r.truncated) {
    const EpisodeEvent ep{env_steps_, episodes_, episode_return_, episode_length_, r.terminated};
    recent_.push_back(episode_return_);
    while (static_cast<int>(recent_.size()) > config_.recent_episodes) recent_.pop_front();
    ++episodes_;
    for (LoopObserver* o : observers_) o->on_episode(*this, ep);
    start_episode();
  } else {
    obs_ = std::move(r.obs);
  }
}

int OffPolicyLoop::train_phase(int collected) {
  // SB3 trains once more than learning_starts steps have been collected.
  if (env_steps_ <= config_.learning_starts) return 0;
  const FlushSubnormals ftz;  // subnormal activations and gradients cost ~100× (nn/optim.h)
  const int n = config_.gradient_steps >= 0 ? config_.gradient_steps : collected;
  for (int i = 0; i < n; ++i) {
    buffer_.sample(agent_.batch_size(), rng_, batch_);
    reward_.reward(RewardBatch{batch_.obs, batch_.actions, batch_.next_obs, batch_.env_reward},
                   batch_.reward);
    if (batch_.reward.size() != batch_.size())
      throw ShapeError(fmt::format("reward model '{}' returned {} rewards for a batch of {}",
                                   reward_.name(), batch_.reward.size(), batch_.size()));
    agent_.update(batch_, rng_);
  }
  return n;
}

void OffPolicyLoop::check_finite() const {
  const std::string what = agent_.non_finite();
  if (!what.empty())
    throw TrainingDiverged(fmt::format(
        "{} diverged at env step {} (update {}): {} not finite; training stopped before saving "
        "that state (lower the learning rate)",
        agent_.algo(), env_steps_, agent_.updates(), what));
}

EvalResult OffPolicyLoop::evaluate_now() {
  EvalResult r = evaluate(
      eval_env_, [&](const Vec& obs) { return agent_.act(obs); }, config_.eval_episodes,
      static_cast<uint64_t>(config_.eval_seed));
  ++evaluations_;
  last_eval_ = r;
  const EvalEvent e{env_steps_, agent_.updates(), r};
  for (LoopObserver* o : observers_) o->on_eval(*this, e);
  return r;
}

void OffPolicyLoop::maybe_evaluate(bool force) {
  const bool due = config_.eval_freq > 0 && env_steps_ >= next_eval_;
  if (due)
    while (next_eval_ <= env_steps_) next_eval_ += config_.eval_freq;
  if (due || force) evaluate_now();
}

bool OffPolicyLoop::run(int64_t stop_at) {
  if (!begun_) throw InvalidState("off-policy loop: run() before begin() or load_state()");
  stop_requested_ = false;
  while (env_steps_ < config_.total_steps && !stop_requested_ &&
         (stop_at < 0 || env_steps_ < stop_at)) {
    // A phase may overshoot total_steps (SB3 collects whole train_freq phases the same way).
    for (int k = 0; k < config_.train_freq; ++k) collect_step();
    const int n = train_phase(config_.train_freq);
    if (n > 0) check_finite();
    // Evaluate before the observers run: a checkpoint written in after_phase then already holds
    // this phase's evaluation, so a resumed run evaluates at the same steps as an unbroken one.
    maybe_evaluate(false);
    const PhaseEvent pe{env_steps_, agent_.updates(), n};
    for (LoopObserver* o : observers_) o->after_phase(*this, pe);
  }
  return finished();
}

// ---- checkpoint state ----

void OffPolicyLoop::save_state(TensorMap& tensors, nlohmann::json& state) const {
  if (!begun_) throw InvalidState("off-policy loop: save_state() before begin()");
  nlohmann::json agent_state = nlohmann::json::object();
  agent_.save_state(tensors, agent_state);
  buffer_.save(tensors, "buffer/");
  const int64_t steps = static_cast<int64_t>(episode_actions_.size()) / act_space_.flat_dim();
  tensors["loop/episode_actions"] =
      Tensor::f32({steps, act_space_.flat_dim()}, episode_actions_.data());
  tensors["loop/obs"] = Tensor::from_vec(obs_);
  state["agent"] = agent_state;
  state["loop"] = {
      {"env_steps", env_steps_},
      {"episodes", episodes_},
      {"evaluations", evaluations_},
      {"next_eval", next_eval_},
      {"recent_returns", std::vector<double>(recent_.begin(), recent_.end())},
      {"episode_return", episode_return_},
      {"episode_length", episode_length_},
      {"episode_rng_state", episode_rng_state_},
      {"rng_state", rng_.state()},
      {"env_id", env_.id()},
  };
  if (last_eval_) state["loop"]["last_eval"] = last_eval_->to_json();
}

void OffPolicyLoop::load_state(const TensorMap& tensors, const nlohmann::json& state,
                               const std::string& source) {
  try {
    const nlohmann::json& l = state.at("loop");
    if (l.at("env_id").get<std::string>() != env_.id())
      throw IoError(fmt::format("{}: checkpoint was written for {}, not {}", source,
                                l.at("env_id").get<std::string>(), env_.id()));
    agent_.load_state(tensors, state.at("agent"), source);
    buffer_.load(tensors, "buffer/", source);
    env_steps_ = l.at("env_steps").get<int64_t>();
    episodes_ = l.at("episodes").get<int64_t>();
    evaluations_ = l.at("evaluations").get<int64_t>();
    next_eval_ = l.at("next_eval").get<int64_t>();
    const auto recent = l.at("recent_returns").get<std::vector<double>>();
    recent_.assign(recent.begin(), recent.end());
    rng_.set_state(l.at("rng_state").get<std::string>());
    last_eval_.reset();
    if (l.contains("last_eval")) {
      EvalResult e;
      e.episodes = l["last_eval"].at("episodes").get<int>();
      e.mean = l["last_eval"].at("mean").get<double>();
      e.std = l["last_eval"].at("std").get<double>();
      e.returns = l["last_eval"].at("returns").get<std::vector<double>>();
      e.lengths = l["last_eval"].at("lengths").get<std::vector<int>>();
      last_eval_ = e;
    }
    // Replay the unfinished episode: the same RNG state and actions reproduce the same state.
    const std::string episode_rng = l.at("episode_rng_state").get<std::string>();
    const int length = l.at("episode_length").get<int>();
    const Vec saved = tensor_at(tensors, "loop/obs", source).to_vec(source + ": loop/obs");
    episode_actions_ = replay_unfinished_episode(
        env_, episode_rng, tensor_at(tensors, "loop/episode_actions", source),
        "loop/episode_actions", "episode_length", length, saved, source);
    episode_rng_state_ = episode_rng;
    obs_ = saved;
    episode_length_ = length;
    episode_return_ = l.at("episode_return").get<double>();
    begun_ = true;
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: malformed loop state ({})", source, e.what()));
  }
}

}  // namespace gairl
