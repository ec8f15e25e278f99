// A scripted OffPolicyAgent for loop tests: a fixed action, counters of what the loop asked for,
// and the rewards of the last batch it was given.
#pragma once

#include "gairl/rl/off_policy.h"

namespace gairl::testing {

class FakeAgent : public OffPolicyAgent {
 public:
  FakeAgent(const Space& obs, const Space& act, Action action)
      : obs_(obs), act_(act), action_(std::move(action)) {}

  std::string algo() const override { return "fake"; }
  int batch_size() const override { return 4; }
  int buffer_size() const override { return 1000; }
  Action explore(const Vec&, Rng&) override {
    ++explores;
    return action_;
  }
  Action act(const Vec&) const override { return action_; }
  void on_env_step(int64_t env_steps, int64_t) override { last_step_seen = env_steps; }
  void update(const TransitionBatch& b, Rng&) override {
    ++updates_;
    last_rewards = b.reward;
    last_env_rewards = b.env_reward;
  }
  int64_t updates() const override { return updates_; }
  Policy policy() const override {
    MlpConfig c;
    c.sizes = {obs_.flat_dim(), act_.is_discrete() ? act_.n() : act_.dim()};
    return Policy(act_.is_discrete() ? PolicyKind::kQGreedy : PolicyKind::kDeterministic, Mlp(c),
                  obs_, act_, "fake", "test");
  }
  std::vector<std::string> stat_names() const override { return {"x"}; }
  std::vector<double> take_stats() override { return {0.0}; }
  std::string non_finite() const override {
    return diverge_at >= 0 && updates_ >= diverge_at ? "losses/x is" : "";
  }
  void save_state(TensorMap&, nlohmann::json& s) const override { s["updates"] = updates_; }
  void load_state(const TensorMap&, const nlohmann::json& s, const std::string&) override {
    updates_ = s.at("updates").get<int64_t>();
  }

  int64_t diverge_at = -1;  // >= 0: non_finite() reports a loss from this many updates on
  int64_t explores = 0;
  int64_t last_step_seen = 0;
  Vec last_rewards, last_env_rewards;

 private:
  Space obs_, act_;
  Action action_;
  int64_t updates_ = 0;
};

}  // namespace gairl::testing
