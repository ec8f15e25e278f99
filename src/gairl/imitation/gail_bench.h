// What `gairl bench gail` measures: TRPO's wall time for a fixed number of CartPole-v1 steps on
// the true reward, and GAIL's wall time and env steps until its deterministic policy reaches a
// target return (evaluated after every round; evaluation time is reported apart). Both count the
// networks' floating-point work as they run (rl/update_flops.h: TRPO's Fisher-vector products,
// line-search tries and value-fit samples as Trpo::work() counted them; the discriminator's
// updates, accuracies and rewards of every round).
#pragma once

#include <cstdint>
#include <string>

#include "gairl/imitation/gail.h"

namespace gairl {

struct TrpoBenchResult {
  int64_t steps = 0;
  int64_t updates = 0;
  double wall_s = 0;     // collection + updates
  double eval_mean = 0;  // of the final policy, 10 episodes
  double flop = 0;       // of the collection and updates timed (trpo_work_flops)
};
TrpoBenchResult bench_trpo(const std::string& env_id, int64_t steps, const TrpoConfig& config,
                           uint64_t seed);

struct GailBenchResult {
  bool reached = false;  // the target was reached within max_steps
  int64_t steps = 0;     // env steps when it was (or when the budget ran out)
  int64_t rounds = 0;
  double train_s = 0;    // GAIL rounds only
  double eval_s = 0;     // the evaluations after each round
  double eval_mean = 0;  // the last evaluation
  double flop = 0;                // of the rounds timed: generator and discriminator
  double discriminator_flop = 0;  // the discriminator's share (gail_discriminator_round_flops)
};
GailBenchResult bench_gail(std::unique_ptr<Env> env, ExpertData demos, const GailConfig& config,
                           double target, int64_t max_steps, int eval_episodes, uint64_t seed);

}  // namespace gairl
