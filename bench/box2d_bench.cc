// Steps per second of LunarLander (random actions, one thread) against Box2D's own World::Step
// on the same world at Gymnasium's iteration counts (6·30 velocity, 2·30 position). The raw
// loops step the environment's world directly, with no engine impulses, contact bookkeeping,
// observation or reward, so they bound from above what any LunarLander on Box2D 2.4.1 with
// Gymnasium's solver settings can reach:
//   raw_world_step/episodes  resets as often as random-action episodes end (their mean length,
//                            measured first), so flight and ground contact mix as in the env;
//   raw_world_step/flight    resets every 20 steps, before a leg can touch the ground: the
//                            lander's two revolute joints and nothing else.
// The resets themselves are not timed in the raw loops (they are in the environment's).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "gairl/core/rng.h"
#include "gairl/envs/box2d/lunar_lander.h"
#include "gairl/envs/registry.h"
#include "rate_reporter.h"

namespace gairl {
namespace {

constexpr float kDt = 1.0f / 50.0f;
constexpr int kVelocityIterations = 6 * 30;  // Gymnasium's world.Step(1/FPS, 6*30, 2*30)
constexpr int kPositionIterations = 2 * 30;

std::unique_ptr<LunarLander> make_lander() {
  std::unique_ptr<Env> env = make_env("LunarLander-v2");
  auto* l = dynamic_cast<LunarLander*>(env.get());
  if (l) env.release();
  return std::unique_ptr<LunarLander>(l);
}

// Mean length of random-action episodes (seed 0, 200 episodes).
double mean_random_episode_length() {
  auto env = make_lander();
  env->reset(0);
  Rng rng(1);
  int64_t steps = 0;
  for (int episodes = 0; episodes < 200; ++steps) {
    StepResult r = env->step(Action::discrete(rng.integer(4)));
    if (r.terminated || r.truncated) {
      ++episodes;
      env->reset();
    }
  }
  return static_cast<double>(steps) / 200.0;
}

void BM_EnvStep(benchmark::State& state) {
  auto env = make_lander();
  env->reset(0);
  Rng rng(1);
  for (auto _ : state) {
    StepResult r = env->step(Action::discrete(rng.integer(4)));
    if (r.terminated || r.truncated) env->reset();
    benchmark::DoNotOptimize(r.reward);
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_RawWorldStep(benchmark::State& state, bool flight_only) {
  auto env = make_lander();
  const int period =
      flight_only ? 20 : std::max(1, static_cast<int>(mean_random_episode_length() + 0.5));
  env->reset(0);
  int k = 0;
  for (auto _ : state) {
    if (k == period) {
      state.PauseTiming();
      env->reset();
      k = 0;
      state.ResumeTiming();
    }
    env->world()->Step(kDt, kVelocityIterations, kPositionIterations);
    ++k;
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["episode_steps"] = period;
}

// The comparison with Gymnasium and with the raw step, after the usual table.
void print_summary(const RateReporter& reporter) {
  constexpr double kGymnasium = 14'000;  // Gymnasium 0.29.1, same kind of machine (issue #3)
  const double env = reporter.rate("env_step/LunarLander-v2");
  const double episodes = reporter.rate("raw_world_step/episodes");
  const double flight = reporter.rate("raw_world_step/flight");
  if (env <= 0 || episodes <= 0 || flight <= 0) return;
  std::printf(
      "LunarLander-v2  env %8.0f steps/s (%.1fx Gymnasium)   raw World::Step %8.0f (%.1fx), in "
      "flight %8.0f (%.1fx)   env/raw %.3f\n",
      env, env / kGymnasium, episodes, episodes / kGymnasium, flight, flight / kGymnasium,
      env / episodes);
}

}  // namespace
}  // namespace gairl

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("env_step/LunarLander-v2", gairl::BM_EnvStep);
  benchmark::RegisterBenchmark("raw_world_step/episodes", gairl::BM_RawWorldStep, false);
  benchmark::RegisterBenchmark("raw_world_step/flight", gairl::BM_RawWorldStep, true);
  return gairl::run_benchmarks(argc, argv, gairl::print_summary);
}
