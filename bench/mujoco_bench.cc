// Steps per second of the MuJoCo tasks (random actions, one thread) against raw mj_step on the
// same model: the raw loop replays the environment's own trajectory (same controls, same resets),
// so the difference is exactly what the environment adds (validation, observation, reward,
// mj_rnePostConstraint, reset noise). Target: the environment within 20 % of raw.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/envs/mujoco/mujoco_env.h"
#include "gairl/envs/registry.h"
#include "rate_reporter.h"

namespace gairl {
namespace {

const char* const kIds[] = {"InvertedDoublePendulum-v4", "Hopper-v4", "HalfCheetah-v4"};

std::unique_ptr<MujocoEnv> make_mujoco(const std::string& id) {
  std::unique_ptr<Env> env = make_env(id);
  auto* m = dynamic_cast<MujocoEnv*>(env.get());
  if (m) env.release();
  return std::unique_ptr<MujocoEnv>(m);
}

Action random_action(Rng& rng, int n) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v(i) = static_cast<float>(rng.uniform(-1, 1));
  return Action::box(v);
}

void BM_EnvStep(benchmark::State& state, const char* id) {
  auto env = make_env(id);
  env->reset(0);
  Rng rng(1);
  const int n = env->action_space().dim();
  for (auto _ : state) {
    StepResult r = env->step(random_action(rng, n));
    if (r.terminated || r.truncated) env->reset();
    benchmark::DoNotOptimize(r.reward);
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}

// The environment's trajectory with random actions: controls per step, and the start state
// (qpos, qvel after the reset noise) of every episode.
struct Trajectory {
  std::vector<VecD> ctrl;
  std::vector<int> episode_start;  // index into starts for the episode that begins at step k, or -1
  std::vector<std::pair<VecD, VecD>> starts;
};

Trajectory record(const char* id, int min_steps) {
  auto env = make_mujoco(id);
  Trajectory tr;
  const mjModel* m = env->model();
  auto save_start = [&] {
    tr.starts.emplace_back(Eigen::Map<const VecD>(env->data()->qpos, m->nq),
                           Eigen::Map<const VecD>(env->data()->qvel, m->nv));
  };
  env->reset(0);
  save_start();
  Rng rng(1);
  bool new_episode = true;
  for (int k = 0;; ++k) {
    Action a = random_action(rng, m->nu);
    tr.ctrl.push_back(a.values.cast<double>());
    tr.episode_start.push_back(new_episode ? static_cast<int>(tr.starts.size()) - 1 : -1);
    StepResult r = env->step(a);
    new_episode = r.terminated || r.truncated;
    if (new_episode) {
      if (k + 1 >= min_steps) break;
      env->reset();
      save_start();
    }
  }
  return tr;
}

void BM_RawMjStep(benchmark::State& state, const char* id) {
  auto env = make_mujoco(id);
  const Trajectory tr = record(id, 5000);
  const mjModel* m = env->model();
  MjDataPtr d(mj_makeData(m));
  const int frame_skip = env->frame_skip();
  size_t k = 0;
  for (auto _ : state) {
    if (tr.episode_start[k] >= 0) {
      const auto& [q, v] = tr.starts[tr.episode_start[k]];
      mj_resetData(m, d.get());
      for (int i = 0; i < m->nq; ++i) d->qpos[i] = q(i);
      for (int i = 0; i < m->nv; ++i) d->qvel[i] = v(i);
      mj_forward(m, d.get());
    }
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = tr.ctrl[k](i);
    for (int s = 0; s < frame_skip; ++s) mj_step(m, d.get());
    benchmark::DoNotOptimize(d->qpos[0]);
    if (++k == tr.ctrl.size()) k = 0;
  }
  // One iteration is one environment step's worth of physics (frame_skip × mj_step).
  state.counters["steps_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["mj_step_per_s"] =
      benchmark::Counter(frame_skip, benchmark::Counter::kIsIterationInvariantRate);
}

// One comparison line per task, after the usual table.
void print_summary(const RateReporter& reporter) {
  for (const char* id : kIds) {
    const double env = reporter.rate(std::string("env_step/") + id);
    const double raw = reporter.rate(std::string("raw_mj_step/") + id);
    if (env <= 0 || raw <= 0) continue;
    std::printf("%-26s env %9.0f steps/s   raw mj_step x frame_skip %9.0f steps/s   env/raw %.3f\n",
                id, env, raw, env / raw);
  }
}

}  // namespace
}  // namespace gairl

int main(int argc, char** argv) {
  for (const char* id : gairl::kIds) {
    benchmark::RegisterBenchmark((std::string("env_step/") + id).c_str(), gairl::BM_EnvStep, id);
    benchmark::RegisterBenchmark((std::string("raw_mj_step/") + id).c_str(), gairl::BM_RawMjStep,
                                 id);
  }
  return gairl::run_benchmarks(argc, argv, gairl::print_summary);
}
