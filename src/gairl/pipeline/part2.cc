// One Part 2 agent's training (GAIRL, DQND/TD3D, DQNH/TD3H) and the helpers the trainer's
// stages share: the stochastic policies' evaluation action, the final evaluation.
#include "gairl/pipeline/part2.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "gairl/core/error.h"
#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/dqn.h"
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

// The final evaluation: the paper's mean over `final_episodes`, and the variance of the final
// policy over `test_runs` further episodes (its stability analysis).
nlohmann::json final_eval(Env& env, const ActFn& act, const PipelineEvalConfig& c) {
  const EvalResult r = evaluate(env, act, c.final_episodes, static_cast<uint64_t>(c.seed));
  const EvalResult t =
      evaluate(env, act, c.test_runs, static_cast<uint64_t>(c.seed + c.final_episodes));
  return {{"eval", r.to_json(false)},
          {"test_runs",
           {{"runs", t.episodes},
            {"mean", t.mean},
            {"variance", t.std * t.std},
            {"returns", t.returns}}}};
}

// One step's reward under `model`: the live page's per-step GAIRL reward.
double step_reward(const RewardModel& model, const Vec& obs, const Vec& action_flat,
                   const Vec& next_obs, double env_reward) {
  const Mat o = obs, a = action_flat, n = next_obs;  // one column each
  Vec r(1), out;
  r[0] = env_reward;
  model.reward(RewardBatch{o, a, n, r}, out);
  return out[0];
}

namespace {

// Part 2 and its baselines: evaluations go to the curve (shifted by `offset` steps, Part 1's),
// steps go to the feedback channel when there is one.
class Part2Observer : public LoopObserver {
 public:
  Part2Observer(Curve& curve, int64_t offset, FeedbackChannel* channel,
                std::function<void(const std::string&)> log, std::string name)
      : curve_(curve),
        offset_(offset),
        channel_(channel),
        log_(std::move(log)),
        name_(std::move(name)) {}
  // The live page's hook: every step, with the episode numbered across the run.
  void set_live(const std::function<void(const LiveStep&)>* live, int episode_offset, double alpha,
                const RewardModel* reward) {
    live_ = live;
    episode_offset_ = episode_offset;
    alpha_ = alpha;
    reward_ = reward;
  }
  void on_step(OffPolicyLoop& loop, const StepEvent& e) override {
    if (channel_)
      channel_->observe(static_cast<int>(e.episode), e.episode_step, e.obs, e.action, e.next_obs,
                        e.env_reward, e.terminated, e.truncated);
    if (live_ && *live_)
      (*live_)(LiveStep{"part2", episode_offset_ + static_cast<int>(e.episode), e.episode_step,
                        loop.env(), e.env_reward, e.terminated, e.truncated, alpha_,
                        step_reward(*reward_, e.obs, e.action_flat, e.next_obs, e.env_reward)});
  }
  void on_eval(OffPolicyLoop&, const EvalEvent& e) override {
    curve_.add(offset_ + e.env_steps, e.result);
    if (log_)
      log_(fmt::format("  {:<6} step {:>7}  return {:7.1f} ± {:5.1f}", name_, e.env_steps,
                       e.result.mean, e.result.std));
  }

 private:
  Curve& curve_;
  int64_t offset_;
  FeedbackChannel* channel_;
  std::function<void(const std::string&)> log_;
  std::string name_;
  const std::function<void(const LiveStep&)>* live_ = nullptr;
  int episode_offset_ = 0;
  double alpha_ = 0;
  const RewardModel* reward_ = nullptr;
};

std::unique_ptr<OffPolicyAgent> make_agent(const GairlRunConfig& c, const Env& env, Rng& rng) {
  if (env.action_space().is_discrete())
    return std::make_unique<Dqn>(c.dqn, env.observation_space(), env.action_space(), c.env, rng);
  return std::make_unique<Td3>(c.td3, env.observation_space(), env.action_space(), c.env, rng);
}

}  // namespace

Part2Result run_part2(const GairlRunConfig& c, const RewardModel& reward, uint64_t seed,
                      Curve& curve, int64_t offset, FeedbackChannel* channel,
                      const std::function<void(const std::string&)>& log, const std::string& name,
                      const std::function<void(const LiveStep&)>* live, int episode_offset,
                      const AgentCheckpoints* ck, const LoadedAgentCheckpoint* from) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<Env> env = make_env(c.env), eval_env = make_env(c.env);
  Rng rng(seed);
  Rng agent_rng = rng.split();
  std::unique_ptr<OffPolicyAgent> agent = make_agent(c, *env, agent_rng);
  ReplayBuffer buffer(agent->buffer_size(), env->observation_space().flat_dim(),
                      env->action_space().flat_dim());
  OffPolicyConfig loop_cfg = c.part2;
  loop_cfg.eval_freq = c.eval.curve_freq;
  loop_cfg.eval_episodes = c.eval.curve_episodes;
  loop_cfg.eval_seed = c.eval.seed;
  OffPolicyLoop loop(loop_cfg, *agent, *env, *eval_env, reward, buffer, rng);
  Part2Observer obs(curve, offset, channel, log, name);
  if (live) obs.set_live(live, episode_offset, c.alpha, &reward);
  loop.add_observer(&obs);
  std::optional<CheckpointObserver> checkpoints;
  if (ck) {
    checkpoints.emplace(*ck, curve, from ? from->wall_s : 0.0, t0,
                        from ? from->next_checkpoint : ck->every);
    loop.add_observer(&*checkpoints);
  }
  if (from)
    loop.load_state(from->tensors, from->state, ck->file.string());
  else
    loop.begin(stream_seed(seed, Stream::kEnvResets));
  try {
    loop.run();
  } catch (const TrainingDiverged& e) {
    throw TrainingDiverged(fmt::format("agent {}: {}{}", name, e.what(),
                                       ck && std::filesystem::exists(ck->file)
                                           ? "; its last checkpoint is kept: " + ck->file.string()
                                           : ""));
  }
  if (channel) channel->flush();
  OffPolicyAgent& a = *agent;
  Part2Result r;
  r.final = final_eval(
      *eval_env, [&a](const Vec& o) { return a.act(o); }, c.eval);
  r.env_steps = loop.env_steps();
  r.policy = agent->policy();
  r.wall_s = (from ? from->wall_s : 0.0) + seconds_since(t0);
  return r;
}

}  // namespace gairl
