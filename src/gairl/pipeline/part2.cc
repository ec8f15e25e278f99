// One off-policy agent's training (GAIRL, DQND/TD3D, DQNH/TD3H) and the helpers the run's agents
// share: the stochastic policies' evaluation action, the final evaluation, a step's reward.
#include "gairl/pipeline/part2.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>

#include "gairl/core/error.h"
#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/dqn.h"
#include "gairl/rl/off_policy_train.h"
#include "gairl/rl/replay_buffer.h"
#include "gairl/rl/td3.h"

namespace gairl {

ActFn stochastic_act(const StochasticPolicy& pi) {
  auto p = std::make_shared<StochasticPolicy>(pi);
  auto raw = std::make_shared<Vec>();
  return [p, raw](const Vec& obs) {
    const int i = p->mode(obs, *raw);
    return p->discrete() ? Action::discrete(i) : Action::box(*raw);
  };
}

FinalEval final_eval(Env& env, const ActFn& act, const PipelineEvalConfig& c) {
  FinalEval e;
  e.eval = evaluate(env, act, c.final_episodes, static_cast<uint64_t>(c.seed));
  e.test_runs = evaluate(env, act, c.test_runs, static_cast<uint64_t>(c.seed + c.final_episodes));
  return e;
}

nlohmann::json final_eval_json(const FinalEval& e) {
  const EvalResult& t = e.test_runs;
  return {{"eval", e.eval.to_json(false)},
          {"test_runs",
           {{"runs", t.episodes},
            {"mean", t.mean},
            {"variance", t.std * t.std},
            {"returns", t.returns}}}};
}

nlohmann::json part2_kept_json(const Part2Kept& k, int64_t offset) {
  return {{"policy", "best"},
          {"env_steps", offset + k.env_steps},
          {"curve_return", k.curve_return},
          {"last", k.last.eval.to_json(false)}};
}

double step_reward(const RewardModel& model, const Vec& obs, const Vec& action_flat,
                   const Vec& next_obs, double env_reward) {
  const Mat o = obs, a = action_flat, n = next_obs;  // one column each
  Vec r(1), out;
  r[0] = env_reward;
  model.reward(RewardBatch{o, a, n, r}, out);
  return out[0];
}

int part2_buffer_size(const GairlRunConfig& c, const Space& action_space) {
  return action_space.is_discrete() ? c.dqn.buffer_size : c.td3.buffer_size;
}

ReplayBuffer demo_transitions(const Dataset& d, const ExpertData& x) {
  ReplayBuffer b(x.size(), static_cast<int>(x.obs.rows()), static_cast<int>(x.actions.rows()));
  int col = 0;
  for (const Episode& e : d.episodes) {
    for (int t = 0; t < e.steps(); ++t, ++col) {
      if (col >= x.size())
        throw InvalidState("part2.prefill: the demonstrations hold more steps than their pairs");
      b.add(x.obs.col(col), x.actions.col(col).data(), e.rewards[t], e.observations.col(t + 1),
            e.terminations[t] != 0, e.truncations[t] != 0);
    }
  }
  if (col != x.size())
    throw InvalidState("part2.prefill: the demonstrations hold fewer steps than their pairs");
  return b;
}

namespace {

// An off-policy agent's evaluations go to its curve (shifted by `offset` steps, Part 1's), and
// its steps to the live page when it has the hook.
class Part2CurveObserver : public LoopObserver {
 public:
  explicit Part2CurveObserver(const Part2Context& p) : p_(p) {}
  void on_step(OffPolicyLoop& loop, const StepEvent& e) override {
    if (p_.stop) p_.stop->check(p_.name);
    if (p_.live && *p_.live)
      (*p_.live)(LiveStep{"part2", p_.episode_offset + static_cast<int>(e.episode), e.episode_step,
                          loop.env(), e.env_reward, e.terminated, e.truncated, p_.config.alpha,
                          step_reward(p_.reward, e.obs, e.action_flat, e.next_obs, e.env_reward)});
    if (p_.policy && *p_.policy && (e.env_steps == 1 || e.env_steps % p_.policy_every == 0)) {
      auto pi = std::make_shared<Policy>(loop.agent().policy());
      (*p_.policy)(LivePolicy{"part2", [pi](const Vec& o) { return pi->act(o); }, e.env_steps});
    }
  }
  void on_eval(OffPolicyLoop&, const EvalEvent& e) override {
    p_.curve.add(p_.offset + e.env_steps, e.result);
    if (p_.eval && *p_.eval)
      (*p_.eval)(LiveEval{"part2", e.result.mean, e.result.episodes, e.env_steps});
    if (p_.log)
      p_.log(fmt::format("  {:<6} step {:>7}  return {:7.1f} ± {:5.1f}", p_.name, e.env_steps,
                         e.result.mean, e.result.std));
  }

 private:
  const Part2Context& p_;
};

// keep_best: a copy of the agent's policy at each curve evaluation at least as good as every
// earlier one (the latest of equal ones: it has trained longer).
class Part2BestKeeper : public LoopObserver {
 public:
  void on_eval(OffPolicyLoop& loop, const EvalEvent& e) override {
    if (best_ && e.result.mean < step_return_.second) return;
    best_.emplace(loop.agent().policy());
    step_return_ = {e.env_steps, e.result.mean};
  }
  const std::optional<Policy>& best() const { return best_; }
  std::pair<int64_t, double> step_return() const { return step_return_; }

 private:
  std::optional<Policy> best_;
  std::pair<int64_t, double> step_return_{0, 0.0};
};

std::unique_ptr<OffPolicyAgent> make_part2_agent(const GairlRunConfig& c, const Env& env,
                                                 Rng& rng) {
  if (env.action_space().is_discrete())
    return std::make_unique<Dqn>(c.dqn, env.observation_space(), env.action_space(), c.env, rng);
  return std::make_unique<Td3>(c.td3, env.observation_space(), env.action_space(), c.env, rng);
}

}  // namespace

Part2Result run_part2(const Part2Context& p) {
  const GairlRunConfig& c = p.config;
  const AgentCheckpoints* ck = p.checkpoints;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<Env> env = make_env(c.env), eval_env = make_env(c.env);
  Rng rng(p.seed);
  Rng agent_rng = rng.split();
  std::unique_ptr<OffPolicyAgent> agent = make_part2_agent(c, *env, agent_rng);
  OffPolicyConfig loop_cfg = c.part2;
  loop_cfg.eval_freq = c.eval.curve_freq;
  loop_cfg.eval_episodes = c.eval.curve_episodes;
  loop_cfg.eval_seed = c.eval.seed;
  int64_t prefilled = 0;
  for (const ReplayBuffer* b : p.prefill) prefilled += b->size();
  const int64_t capacity = std::min<int64_t>(
      agent->buffer_size(), replay_capacity(agent->buffer_size(), loop_cfg) + prefilled);
  ReplayBuffer buffer(static_cast<int>(capacity), env->observation_space().flat_dim(),
                      env->action_space().flat_dim());
  OffPolicyLoop loop(loop_cfg, *agent, *env, *eval_env, p.reward, buffer, rng);
  for (LoopObserver* o : p.observers) loop.add_observer(o);
  Part2CurveObserver curve(p);
  loop.add_observer(&curve);
  Part2BestKeeper best;
  if (p.keep_best) loop.add_observer(&best);
  std::optional<CheckpointObserver> checkpoints;
  if (ck) {
    checkpoints.emplace(*ck, p.curve, p.from ? p.from->wall_s : 0.0, t0,
                        p.from ? p.from->next_checkpoint : ck->every);
    loop.add_observer(&*checkpoints);
  }
  if (p.from && ck)
    loop.load_state(p.from->tensors, p.from->state, ck->file.string());
  else {
    for (const ReplayBuffer* b : p.prefill) buffer.append(*b);
    if (prefilled > 0 && p.log)
      p.log(fmt::format("  {:<6} replay buffer starts with {} transitions (part2.prefill)", p.name,
                        prefilled));
    loop.begin(stream_seed(p.seed, Stream::kEnvResets));
  }
  try {
    loop.run();
  } catch (const TrainingDiverged& e) {
    throw TrainingDiverged(fmt::format("agent {}: {}{}", p.name, e.what(),
                                       ck && std::filesystem::exists(ck->file)
                                           ? "; its last checkpoint is kept: " + ck->file.string()
                                           : ""));
  }
  OffPolicyAgent& a = *agent;
  Part2Result r;
  r.final = final_eval(
      *eval_env, [&a](const Vec& o) { return a.act(o); }, c.eval);
  r.env_steps = loop.env_steps();
  r.prefilled = prefilled;
  r.policy = agent->policy();
  if (best.best()) {
    const Policy& kept = *best.best();
    r.kept = Part2Kept{best.step_return().first, best.step_return().second, r.final};
    r.final = final_eval(
        *eval_env, [&kept](const Vec& o) { return kept.act(o); }, c.eval);
    r.policy = kept;
  }
  r.wall_s = (p.from ? p.from->wall_s : 0.0) + seconds_since(t0);
  return r;
}

}  // namespace gairl
