// The GAIL round (Algorithm 1, Part 1 without feedback), Part 1's stopping rule and the agent loop.
#include "gairl/imitation/gail.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/rl/agent_state.h"

namespace gairl {

void GailConfig::validate(const SettingsContext& c) const {
  c.require(g_steps > 0, "g_steps", "> 0", g_steps);
  c.require(d_steps > 0, "d_steps", "> 0", d_steps);
  c.require(d_steps <= trpo.timesteps_per_batch, "d_steps", "<= trpo.timesteps_per_batch", d_steps);
  c.require(stop_expert_accuracy >= 0 && stop_expert_accuracy <= 1, "stop_expert_accuracy",
            "in [0, 1]", stop_expert_accuracy);
  c.require(stop_generator_accuracy >= 0 && stop_generator_accuracy <= 1, "stop_generator_accuracy",
            "in [0, 1]", stop_generator_accuracy);
  c.require(total_steps > 0, "total_steps", "> 0", total_steps);
}

namespace {
// GAIL's three streams: successive draws of one master Rng(seed).
struct GailStreams {
  uint64_t generator;           // TRPO's (its initial weights, actions, episode resets)
  uint64_t expert_minibatches;  // the demonstrations D is updated against
  uint64_t discriminator;       // D's initial weights
  explicit GailStreams(uint64_t seed) {
    Rng master(seed);
    generator = master.next_u64();
    expert_minibatches = master.next_u64();
    discriminator = master.next_u64();
  }
};
}  // namespace

Gail::Gail(std::unique_ptr<Env> env, ExpertData expert, const GailConfig& config, uint64_t seed)
    : config_((validate_settings(config, SettingsContext{"gail settings", "", nullptr}), config)),
      expert_(std::move(expert)),
      trpo_(std::move(env), config.trpo, GailStreams(seed).generator),
      c_gail_(d_),
      rng_(GailStreams(seed).expert_minibatches) {
  const Env& e = trpo_.env();
  if (expert_.size() == 0) throw ConfigError("gail: the demonstrations hold no steps");
  if (expert_.obs.rows() != e.observation_space().flat_dim() ||
      expert_.actions.rows() != e.action_space().flat_dim())
    throw ConfigError(fmt::format(
        "gail: demonstrations have {}-value observations and {}-value actions, {} expects {} "
        "and {}",
        expert_.obs.rows(), expert_.actions.rows(), e.id(), e.observation_space().flat_dim(),
        e.action_space().flat_dim()));
  Rng d_rng(GailStreams(seed).discriminator);
  d_ = Discriminator(e.observation_space(), e.action_space(), config_.discriminator, d_rng);
}

GailRound Gail::round() {
  GailRound r;
  r.round = rounds_;
  const RewardModel& reward = policy_reward_ ? *policy_reward_ : c_gail_;
  double reward_sum = 0;
  for (int g = 0; g < config_.g_steps; ++g) {
    const TrpoBatch& b = trpo_.collect();
    if (g == 0) {
      // D_i → D_{i+1} on this batch against the demonstrations (Algorithm 1, Part 1, line 10).
      const int m = b.size() / config_.d_steps;
      Mat both(b.obs.rows(), 2 * m);
      for (int k = 0; k < config_.d_steps; ++k) {
        expert_.sample(m, rng_, exp_obs_, exp_act_);
        both << b.obs.middleCols(k * m, m), exp_obs_;
        d_.update_obs_stats(both);
        r.discriminator = d_.update(b.obs.middleCols(k * m, m), b.actions.middleCols(k * m, m),
                                    exp_obs_, exp_act_);
      }
      r.accuracy = d_.accuracy(b.obs, b.actions, expert_.obs, expert_.actions);
      if (before_policy_) before_policy_(b);
    }
    // π_i → π_{i+1} with TRPO on the reward of D_{i+1} (line 11).
    r.last_policy_update = trpo_.update(reward);
    reward_sum += r.last_policy_update.reward_mean;
  }
  r.policy_reward_mean = reward_sum / config_.g_steps;
  r.converged = r.accuracy.expert >= config_.stop_expert_accuracy &&
                r.accuracy.generator >= config_.stop_generator_accuracy;
  ++rounds_;
  r.total_steps = trpo_.total_steps();
  return r;
}

void Gail::run(const std::function<bool(const GailRound&)>& on_round, int64_t max_steps) {
  const int64_t budget = max_steps >= 0 ? max_steps : config_.total_steps;
  while (trpo_.total_steps() < budget) {
    const GailRound r = round();
    if (on_round && !on_round(r)) return;
  }
}

bool Gail::run_part1(const std::function<bool(const GailRound&)>& on_round, int64_t max_steps) {
  const int64_t budget = max_steps >= 0 ? max_steps : config_.total_steps;
  while (trpo_.total_steps() < budget) {
    const GailRound r = round();
    if (on_round && !on_round(r)) return false;
    if (r.converged) return true;
  }
  return false;
}

void Gail::save_state(TensorMap& tensors, nlohmann::json& state) const {
  nlohmann::json trpo = nlohmann::json::object();
  trpo_.save_state(tensors, trpo);
  d_.save_state(tensors, "gail/discriminator/");
  state["trpo"] = trpo;
  state["gail"] = {{"rng_state", rng_.state()}, {"rounds", rounds_}};
}

void Gail::load_state(const TensorMap& tensors, const nlohmann::json& state,
                      const std::string& source) {
  const nlohmann::json g = json_field<nlohmann::json>(state, "gail", source);
  trpo_.load_state(tensors, json_field<nlohmann::json>(state, "trpo", source), source);
  d_.load_state(tensors, "gail/discriminator/", source);
  rng_.set_state(json_field<std::string>(g, "rng_state", source));
  rounds_ = json_field<int64_t>(g, "rounds", source);
}

}  // namespace gairl
