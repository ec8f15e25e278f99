// `gairl env …`: list the environment ids, replay reference episodes through our environments,
// and measure environment steps per second.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/envs/replay.h"

namespace gairl::app {
namespace {

// Other tasks may still be stubs while the project grows; those are listed and skipped, not fatal.
bool not_implemented(const Error& e) {
  return std::string(e.what()).find("not implemented yet") != std::string::npos;
}

void run_list() {
  struct Row {
    std::string id, obs, act, limit;
  };
  std::vector<Row> rows = {{"id", "observation space", "action space", "time limit"}};
  for (const std::string& id : env_ids()) {
    try {
      auto env = make_env(id);
      const int limit = env->spec().max_episode_steps;
      rows.push_back({id, env->observation_space().describe(), env->action_space().describe(),
                      limit > 0 ? std::to_string(limit) : "none"});
    } catch (const Error& e) {
      rows.push_back({id, not_implemented(e) ? "(not implemented yet)" : e.what(), "", ""});
    }
  }
  size_t w[3] = {0, 0, 0};
  for (const Row& r : rows) {
    w[0] = std::max(w[0], r.id.size());
    w[1] = std::max(w[1], r.obs.size());
    w[2] = std::max(w[2], r.act.size());
  }
  for (const Row& r : rows)
    fmt::print("{:<{}}  {:<{}}  {:<{}}  {}\n", r.id, w[0], r.obs, w[1], r.act, w[2], r.limit);
}

void run_replay(const std::string& in_path, const std::string& out_path) {
  const nlohmann::json doc = read_json_file(in_path);
  std::vector<ReplayComparison> cmp;
  const nlohmann::json out = replay_document(doc, in_path, &cmp);

  const std::filesystem::path out_file(out_path);
  if (out_file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(out_file.parent_path(), ec);
  }
  std::ofstream os(out_file);
  if (!os) throw IoError(fmt::format("{}: cannot open for writing", out_path));
  os << out.dump() << '\n';
  if (!os) throw IoError(fmt::format("{}: write failed", out_path));

  // A one-line verdict per episode, so a replay doubles as a parity check.
  fmt::print("{}: {} episodes replayed into {}\n", doc["env_id"].get<std::string>(), cmp.size(),
             out_path);
  for (size_t i = 0; i < cmp.size(); ++i) {
    const ReplayComparison& c = cmp[i];
    if (!c.comparable) {
      fmt::print("  episode {}: {} steps (recording not comparable)\n", i, c.length);
      continue;
    }
    fmt::print(
        "  episode {}: {} steps (recorded {}), max |obs diff| {:.3g}, max |reward diff| "
        "{:.3g}, flags {}\n",
        i, c.length, c.reference_length, c.max_obs_diff, c.max_reward_diff,
        c.flags_equal ? "equal" : "DIFFER");
  }
}

// This thread's CPU time in seconds: on a shared machine it shows what one core does when the
// scheduler hands the thread to others (wall-clock steps/s then understate the environment).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct BenchResult {
  int64_t steps = 0;
  double wall_s = 0, cpu_s = 0;
};

// Steps `env` with uniformly random actions, resetting at episode ends.
BenchResult bench_env(Env& env, int64_t steps, uint64_t seed) {
  Rng rng(seed);
  const Space& space = env.action_space();
  Action action = space.is_discrete() ? Action::discrete(0) : Action::box(Vec::Zero(space.dim()));
  auto run = [&](int64_t n) {
    for (int64_t i = 0; i < n; ++i) {
      if (space.is_discrete()) {
        action.index = rng.integer(space.n());
      } else {
        for (int d = 0; d < space.dim(); ++d)
          action.values(d) = static_cast<float>(rng.uniform(space.low()(d), space.high()(d)));
      }
      const StepResult r = env.step(action);
      if (r.terminated || r.truncated) env.reset();
    }
  };
  using Clock = std::chrono::steady_clock;
  env.reset(seed);
  run(1000);  // warm caches and branch predictors
  BenchResult b;
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_seconds();
  auto measure = [&] {
    b.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    b.cpu_s = thread_cpu_seconds() - c0;
  };
  if (steps > 0) {
    run(steps);
    b.steps = steps;
    measure();
  } else {
    // No --steps: grow the batch until about a second has been measured.
    for (int64_t batch = 1000; b.wall_s < 1.0; batch *= 2) {
      run(batch);
      b.steps += batch;
      measure();
    }
  }
  return b;
}

void run_bench(const std::string& only, int64_t steps, uint64_t seed) {
  std::vector<std::string> ids = only.empty() ? env_ids() : std::vector<std::string>{only};
  for (const std::string& id : ids) {
    std::unique_ptr<Env> env;
    try {
      env = make_env(id);
    } catch (const Error& e) {
      if (!only.empty() || !not_implemented(e)) throw;
      std::fprintf(stderr, "gairl env bench: skipping %s (%s)\n", id.c_str(), e.what());
      continue;
    }
    const BenchResult b = bench_env(*env, steps, seed);
    const nlohmann::json line = {{"env", id},
                                 {"steps_per_s", std::round(b.steps / b.wall_s)},
                                 {"steps_per_cpu_s", std::round(b.steps / b.cpu_s)},
                                 {"steps", b.steps}};
    fmt::print("{}\n", line.dump());
    std::fflush(stdout);
  }
}

const CommandRegistrar kEnvCommands(20, [](CLI::App& root) {
  CLI::App& env =
      command_group(root, "env", "Environments: list, replay reference episodes, benchmark");

  env.add_subcommand("list", "Print every environment id with its spaces and time limit")
      ->callback(run_list);

  auto* replay = env.add_subcommand(
      "replay",
      "Replay reference episodes (shared/reference/gymnasium/README.md format) through our "
      "environment and write what it produced in the same format");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  replay->add_option("IN", *in, "reference document (JSON)")->required();
  replay->add_option("--out", *out, "where to write the replayed document (JSON)")->required();
  replay->callback([in, out] { run_replay(*in, *out); });

  auto* bench = env.add_subcommand(
      "bench",
      "Environment steps per second with uniformly random actions, one thread; one JSON "
      "line per id");
  auto id = std::make_shared<std::string>();
  auto steps = std::make_shared<int64_t>(0);
  auto seed = std::make_shared<uint64_t>(0);
  bench->add_option("--env", *id, "only this id (default: every id)");
  bench->add_option("--steps", *steps, "steps to time (default: as many as fit in about 1 s)")
      ->check(CLI::NonNegativeNumber);
  bench->add_option("--seed", *seed, "seed of the environment and of the random actions");
  bench->callback([id, steps, seed] { run_bench(*id, *steps, *seed); });
});

}  // namespace
}  // namespace gairl::app
