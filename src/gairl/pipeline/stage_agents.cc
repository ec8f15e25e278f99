// The agents of a `gairl run` (see stage_agents.h).
#include "gairl/pipeline/stage_agents.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

#include "gairl/envs/registry.h"
#include "gairl/imitation/bc.h"
#include "gairl/pipeline/part2.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {

namespace {
nlohmann::json stage_params_json(const Vec& v) {
  return nlohmann::json(std::vector<float>(v.data(), v.data() + v.size()));
}
}  // namespace

std::optional<EvalResult> GeneratorCurve::add(Curve& a, Curve* b, const char* name) {
  std::optional<EvalResult> last;
  while (gail_.total_steps() >= next_) {
    const EvalResult r = evaluate(eval_env_, stochastic_act(gail_.generator().policy()),
                                  eval_.curve_episodes, static_cast<uint64_t>(eval_.seed));
    a.add(gail_.total_steps(), r);
    if (b) b->add(gail_.total_steps(), r);
    run_.say(fmt::format("  {:<6} step {:>7}  return {:7.1f} ± {:5.1f}", name, gail_.total_steps(),
                         r.mean, r.std));
    next_ += eval_.curve_freq;
    last = r;
  }
  return last;
}

nlohmann::json BcAgent::train(StageRunner& run, const AgentCheckpoints&,
                              const LoadedAgentCheckpoint*) {
  const auto t = std::chrono::steady_clock::now();
  const GairlRunConfig& c = in_.c;
  Bc bc(probe_.observation_space(), probe_.action_space(), c.bc,
        stream_seed(static_cast<uint64_t>(c.seed), Stream::kBc));
  bc.fit(demos_);
  const std::unique_ptr<Env> eval_env = make_env(c.env);
  const FinalEval e = final_eval(*eval_env, stochastic_act(bc.policy()), c.eval);
  run.curve(name()).add(0, e.eval);
  nlohmann::json a = final_eval_json(e);
  a["env_steps"] = 0;
  a["wall_s"] = seconds_since(t);
  run.say_return(name(), a);
  return {{"agent", a}};
}

int64_t GairlAgent::checkpoint_every() const {
  return alg_.source.checkpointable() ? alg_.o.checkpoint_every : 0;
}

nlohmann::json GairlAgent::train(StageRunner& run, const AgentCheckpoints& ck,
                                 const LoadedAgentCheckpoint* from) {
  Part2Result r = gairl_part2(alg_, d_frozen_,
                              Part2Stage{run.curve(name()), ck, from, in_.part1_steps, run.log(),
                                         run.log_path(), &run.stop()});
  const GairlRunConfig& c = in_.c;
  // The last feedback has been taken: a replay says how much of its log the run reached, and a
  // run that reached none of it fails here, before its policy and record are saved.
  nlohmann::json replayed;
  if (replay_) {
    bool partial = false;
    const std::string text =
        replay_coverage(c.feedback.replay_log, replay_->delivered(), replay_->total(), &partial);
    if (partial) std::fprintf(stderr, "warning: gairl: %s\n", text.c_str());
    if (!partial) run.say("gairl: " + text);
    replayed = {{"log", c.feedback.replay_log},
                {"delivered", replay_->delivered()},
                {"events", replay_->total()}};
  }
  nlohmann::json a = final_eval_json(r.final);
  a["env_steps"] = in_.part1_steps + r.env_steps;
  a["wall_s"] = in_.part1_wall + r.wall_s;
  a["part1"] = {{"env_steps", in_.part1_steps},
                {"converged", part1_.converged},
                {"rounds", part1_.rounds},
                {"accuracy", part1_.accuracy},
                {"feedback_events", part1_.feedback.events}};
  if (r.kept) a["kept"] = part2_kept_json(*r.kept, in_.part1_steps);
  if (r.prefilled > 0) a["prefilled"] = r.prefilled;  // part2.prefill's transitions
  // The GAIRL agent's final policy (gairl eval / gairl serve --replay load it).
  r.policy->extra["agent"] = "gairl";
  r.policy->save(run.dir() / "policies" / "gairl");
  a["policy"] = "policies/gairl";
  run.say_return(name(), a);
  nlohmann::json record = {{"agent", a},
                           {"feedback", alg_.channel.counts()},
                           {"h_params", stage_params_json(alg_.h.net().params())}};
  if (replay_) record["replay"] = replayed;
  return record;
}

nlohmann::json FixedRewardAgent::train(StageRunner& run, const AgentCheckpoints& ck,
                                       const LoadedAgentCheckpoint* from) {
  const GairlRunConfig& c = in_.c;
  Part2Context p{.config = c,
                 .reward = reward_,
                 .seed = stream_seed(static_cast<uint64_t>(c.seed), stream_),
                 .name = name_,
                 .curve = run.curve(name_),
                 .offset = in_.part1_steps,
                 .log = run.log(),
                 .checkpoints = &ck,
                 .from = from,
                 .stop = &run.stop()};
  const Part2Result r = run_part2(p);
  nlohmann::json a = final_eval_json(r.final);
  a["env_steps"] = in_.part1_steps + r.env_steps;
  a["wall_s"] = in_.part1_wall + r.wall_s;
  run.say_return(name_, a);
  return {{"agent", a}};
}

nlohmann::json GailAgent::train(StageRunner& run, const AgentCheckpoints& ck,
                                const LoadedAgentCheckpoint* from) {
  const auto t = std::chrono::steady_clock::now();
  const GairlRunConfig& c = in_.c;
  Curve& curve = run.curve(name());
  double wall_before = 0;
  int64_t next_ck = ck.every;
  if (from) {
    gail_.load_state(from->tensors, from->state, ck.file.string());
    points_.set_next(json_field<int64_t>(from->state, "next_curve", ck.file.string()));
    wall_before = from->wall_s;
    next_ck = from->next_checkpoint;
  }
  const int64_t part1 = in_.part1_steps, budget = part1 + c.part2.total_steps;
  gail_.run(
      [&](const GailRound&) {
        run.stop().check(name());
        points_.add(curve, nullptr, "gail");
        const int64_t at = gail_.total_steps() - part1;
        if (ck.every > 0 && at >= next_ck && gail_.total_steps() < budget) {
          while (next_ck <= at) next_ck += ck.every;
          TensorMap tensors;
          nlohmann::json state = nlohmann::json::object();
          gail_.save_state(tensors, state);
          state["next_curve"] = points_.next();
          state["loop"] = {{"env_steps", at}};
          write_agent_checkpoint(ck, tensors, std::move(state), curve.bytes(),
                                 wall_before + seconds_since(t), next_ck, at);
        }
        return true;
      },
      budget);
  const FinalEval e =
      final_eval(points_.eval_env(), stochastic_act(gail_.generator().policy()), c.eval);
  nlohmann::json a = final_eval_json(e);
  a["env_steps"] = gail_.total_steps();
  a["wall_s"] = in_.part1_wall + wall_before + seconds_since(t);
  run.say_return(name(), a);
  return {{"agent", a}};
}

}  // namespace gairl
