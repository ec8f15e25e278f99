// The TRPO and GAIL timings of `gairl bench gail`.
#include "gairl/imitation/gail_bench.h"

#include <chrono>

#include "gairl/envs/registry.h"
#include "gairl/rl/trpo_train.h"
#include "gairl/rl/update_flops.h"

namespace gairl {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
// What Trpo::work() counts, in FLOP, for this learner's networks.
double trpo_flops_so_far(const Trpo& trpo) {
  return trpo_work_flops(trpo.work(), mlp_macs(trpo.policy().net().sizes()),
                         mlp_macs(trpo.value_function().net().sizes()));
}
}  // namespace

TrpoBenchResult bench_trpo(const std::string& env_id, int64_t steps, const TrpoConfig& config,
                           uint64_t seed) {
  Trpo trpo(make_env(env_id), config, seed);
  EnvReward reward;
  const auto t0 = std::chrono::steady_clock::now();
  while (trpo.total_steps() < steps) trpo.iterate(reward);
  TrpoBenchResult r;
  r.wall_s = seconds_since(t0);
  r.steps = trpo.total_steps();
  r.updates = trpo.updates();
  r.flop = trpo_flops_so_far(trpo);
  auto env = make_env(env_id);
  r.eval_mean = evaluate_stochastic(trpo.policy(), *env, 10, 1'000'000).mean;
  return r;
}

GailBenchResult bench_gail(std::unique_ptr<Env> env, ExpertData demos, const GailConfig& config,
                           double target, int64_t max_steps, int eval_episodes, uint64_t seed) {
  const std::string id = env->id();
  auto eval_env = make_env(id);
  Gail gail(std::move(env), std::move(demos), config, seed);
  GailBenchResult r;
  auto t = std::chrono::steady_clock::now();
  gail.run(
      [&](const GailRound& round) {
        r.train_s += seconds_since(t);
        const auto e0 = std::chrono::steady_clock::now();
        r.eval_mean =
            evaluate_stochastic(gail.generator().policy(), *eval_env, eval_episodes, 1'000'000)
                .mean;
        r.eval_s += seconds_since(e0);
        r.steps = round.total_steps;
        r.rounds = round.round + 1;
        r.reached = r.eval_mean >= target;
        r.discriminator_flop += gail_discriminator_round_flops(
            config.trpo.timesteps_per_batch, config.d_steps, config.g_steps, gail.expert().size(),
            mlp_macs(gail.discriminator().net().sizes()));
        t = std::chrono::steady_clock::now();
        return !r.reached;
      },
      max_steps);
  r.flop = trpo_flops_so_far(gail.generator()) + r.discriminator_flop;
  return r;
}

}  // namespace gairl
