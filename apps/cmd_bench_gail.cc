// `gairl bench gail`: wall time and env steps for GAIL to reach a return on CartPole-v1 from
// demonstrations (the shipped dataset, or the hand-written controller's), and TRPO's wall time
// for a fixed number of steps; compared with the reference Python libraries measured on the
// same kind of machine (docs/performance.md). Each prints the networks' FLOP as counted in the run
// (per TRPO update, per GAIL round and discriminator update: rl/update_flops.h), the GFLOP/s
// achieved over its timed part (TRPO: collection included; GAIL: evaluations excluded) and its
// ratio to the float32 GEMM peak measured at the start of the same command (nn/bench_cases.h).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/settings.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/imitation/gail_bench.h"
#include "gairl/imitation/gail_train.h"
#include "gairl/nn/bench_cases.h"
#include "gairl/rl/update_flops.h"

namespace gairl::app {
namespace {

// Reference numbers, PyTorch on OpenBLAS (one thread), 2-core machines of this kind (issue #23):
// imitation 1.0.1 GAIL with a PPO generator takes 42.8 s for 196,608 steps; sb3-contrib TRPO was
// 12.5x slower than gairl's TRPO on the same workload (no absolute figure was recorded). With
// Debian's reference BLAS they had been 106 s and 72 s (issue 5), which overstated the ratios.
constexpr double kImitationSeconds = 42.8;
constexpr double kSb3TrpoRatio = 12.5;

struct BenchOptions {
  std::string demos;  // empty: shipped dataset if present, else the controller
  std::string config;
  uint64_t seed = 0;
  int64_t trpo_steps = 100'352;
  int64_t max_steps = 400'000;
  double target = 475;
  int demo_episodes = 10;
  bool skip_trpo = false;
};

void run(const BenchOptions& o) {
  GailConfig gail_cfg;
  if (!o.config.empty()) {
    ConfigFile doc = ConfigFile::load(o.config);
    doc.section("gail", gail_cfg);
  }
  const double peak = measure_gemm_peak_gflops();
  nlohmann::json out = {
      {"bench", "gail"}, {"env", "CartPole-v1"}, {"seed", o.seed}, {"peak_gflops", peak}};
  if (!o.skip_trpo) {
    const TrpoBenchResult t = bench_trpo("CartPole-v1", o.trpo_steps, gail_cfg.trpo, o.seed);
    const FlopRate rate = flop_rate(t.flop, t.wall_s, peak);
    const double per_update = t.updates > 0 ? t.flop / static_cast<double>(t.updates) : 0.0;
    fmt::print(
        "TRPO  CartPole-v1  {} steps ({} updates) in {:.2f} s ({:.0f} steps/s), final "
        "eval {:.1f};  sb3-contrib TRPO (OpenBLAS) was {:.1f}x slower on issue #23's run\n"
        "TRPO  {:.2f} MFLOP per update (counted), {:.2f} GFLOP/s, {:.3f} of the {:.1f} GFLOP/s "
        "GEMM peak\n",
        t.steps, t.updates, t.wall_s, t.steps / t.wall_s, t.eval_mean, kSb3TrpoRatio,
        per_update / 1e6, rate.gflops, rate.peak_ratio, peak);
    out["trpo"] = {{"steps", t.steps},
                   {"updates", t.updates},
                   {"wall_s", t.wall_s},
                   {"eval_mean", t.eval_mean},
                   {"flop_per_update", per_update},
                   {"gflops", rate.gflops},
                   {"peak_ratio", rate.peak_ratio},
                   {"sb3_contrib_openblas_ratio_issue23", kSb3TrpoRatio}};
    std::fflush(stdout);
  }

  auto env = make_env("CartPole-v1");
  std::string source = o.demos;
  ExpertData demos;
  if (source.empty()) {
    try {
      source = find_data("data/demos/CartPole-v1/optimal").string();
    } catch (const IoError&) {
      source.clear();
    }
  }
  if (!source.empty()) {
    demos = load_demonstrations(source, *env, o.demo_episodes);
  } else {
    source = "hand-written controller (imitation/controller_demos.h)";
    demos = expert_data(cartpole_controller_demos(o.demo_episodes, 0), *env, "controller");
  }
  const double demo_return = demos.return_mean;
  const GailBenchResult g =
      bench_gail(std::move(env), std::move(demos), gail_cfg, o.target, o.max_steps, 10, o.seed);
  fmt::print("GAIL  CartPole-v1  demos: {} ({:.1f} mean return)\n", source, demo_return);
  if (g.reached)
    fmt::print(
        "GAIL  reached {:.1f} >= {} after {} steps ({} rounds) in {:.2f} s training (+{:.2f} "
        "s evaluating);  imitation 1.0.1 (OpenBLAS) {} s for its fixed 196,608-step budget\n",
        g.eval_mean, o.target, g.steps, g.rounds, g.train_s, g.eval_s, kImitationSeconds);
  else
    fmt::print("GAIL  did NOT reach {} within {} steps ({:.2f} s); last eval {:.1f}\n", o.target,
               g.steps, g.train_s, g.eval_mean);
  const FlopRate rate = flop_rate(g.flop, g.train_s, peak);
  const double per_round = g.rounds > 0 ? g.flop / static_cast<double>(g.rounds) : 0.0;
  const double d_per_round =
      g.rounds > 0 ? g.discriminator_flop / static_cast<double>(g.rounds) : 0.0;
  fmt::print(
      "GAIL  {:.2f} MFLOP per round (counted; {:.2f} of it the discriminator's updates, "
      "accuracies and rewards), {:.2f} GFLOP/s, {:.3f} of the {:.1f} GFLOP/s GEMM peak\n",
      per_round / 1e6, d_per_round / 1e6, rate.gflops, rate.peak_ratio, peak);
  out["gail"] = {{"demos", source},          {"demos_return", demo_return},
                 {"target", o.target},       {"reached", g.reached},
                 {"steps", g.steps},         {"rounds", g.rounds},
                 {"train_s", g.train_s},     {"eval_s", g.eval_s},
                 {"eval_mean", g.eval_mean}, {"imitation_openblas_budget_s", kImitationSeconds},
                 {"flop_per_round", per_round},
                 {"discriminator_flop_per_round", d_per_round},
                 {"gflops", rate.gflops},      {"peak_ratio", rate.peak_ratio}};
  fmt::print("{}\n", out.dump());
}

const CommandRegistrar kBenchGail(60, [](CLI::App& root) {
  CLI::App& bench = command_group(root, "bench", "Benchmarks");
  auto* cmd = bench.add_subcommand(
      "gail", "GAIL on CartPole-v1: time and steps to reach a return; TRPO's time for N steps");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--demos", o->demos,
                  "demonstration dataset (default: data/demos/CartPole-v1/optimal if present, "
                  "else the hand-written controller)");
  cmd->add_option("--config", o->config, "TOML file whose [gail] table replaces the defaults");
  cmd->add_option("--seed", o->seed, "seed of both runs");
  cmd->add_option("--trpo-steps", o->trpo_steps, "TRPO steps to time (default 100352)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-steps", o->max_steps, "GAIL's step budget (default 400000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--target", o->target, "return GAIL must reach (default 475)");
  cmd->add_option("--demo-episodes", o->demo_episodes, "demonstrated episodes used (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-trpo", o->skip_trpo, "only the GAIL measurement");
  cmd->callback([o] { run(*o); });
});

}  // namespace
}  // namespace gairl::app
