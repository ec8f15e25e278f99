// gairl bench rl: end-to-end timings of the learners. Case "dqn-cartpole" is rl-baselines3-zoo's
// CartPole-v1 DQN workload (configs/bench/sb3-zoo-dqn-cartpole.toml; SB3 2.2.1 with PyTorch on
// OpenBLAS, one thread, needs 39.9 s for it on these machines: issue #23's measurement, seed 1);
// case "td3-hopper" times TD3 with the paper's 2×100 networks on Hopper-v4 for a short run. One
// JSON line per case, each with the nominal FLOP of one gradient step from the network shapes
// (rl/update_flops.h), the GFLOP/s the whole run achieved (env steps, evaluations and files
// included, so a lower bound of the updates' own rate) and its ratio to the float32 GEMM peak
// measured at the start of the same command (nn/bench_cases.h).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/nn/bench_cases.h"
#include "gairl/rl/trainers.h"
#include "gairl/rl/update_flops.h"

namespace gairl::app {
namespace {
namespace fs = std::filesystem;

// SB3 2.2.1 on the zoo workload, PyTorch with OpenBLAS (libopenblas0-pthread, one thread), seed
// 1, on a 2-core machine of this kind (issue #23). Debian's reference BLAS made it 159–179 s.
constexpr double kSb3ZooDqnSeconds = 39.9;

struct BenchArgs {
  std::string which = "all";
  int64_t td3_steps = 12'000;
  int dqn_seeds = 5;
  bool keep = false;
  double peak_gflops = 0;  // measured once, before the cases
};

std::vector<int> hidden_of(const nlohmann::json& net) {
  return net.at("hidden").get<std::vector<int>>();
}

// The FLOP fields of a case's line: per gradient step, achieved over the run, against the peak.
void add_flops(nlohmann::json& line, double flop_per_update, const nlohmann::json& summary,
               double peak_gflops) {
  const FlopRate r = flop_rate(flop_per_update * summary.at("updates").get<double>(),
                               summary.at("wall_s").get<double>(), peak_gflops);
  line["flop_per_update"] = flop_per_update;
  line["gflops"] = r.gflops;
  line["peak_gflops"] = r.peak_gflops;
  line["peak_ratio"] = r.peak_ratio;
}

fs::path scratch_dir(const std::string& name) {
  return fs::temp_directory_path() / fmt::format("gairl-bench-{}-{}", name, ::getpid());
}

// The workload once per seed 0 … n−1 (its final evaluation depends on the seed: DQN with the
// zoo's setting oscillates once it has learnt), then a line with the median wall time and the
// seeds whose final evaluation reaches 475.
void dqn_cartpole(const BenchArgs& a) {
  std::vector<double> walls;
  nlohmann::json evals = nlohmann::json::array();
  int reached = 0;
  for (int seed = 0; seed < a.dqn_seeds; ++seed) {
    TrainRequest req;
    req.algo = "dqn";
    req.config = find_data("configs/bench/sb3-zoo-dqn-cartpole.toml");
    req.out_dir = scratch_dir(fmt::format("dqn-{}", seed));
    req.seed = static_cast<uint64_t>(seed);
    req.progress = false;
    const TrainResult r = run_training(req);
    const auto& s = r.summary;
    const double wall = s["wall_s"].get<double>();
    const double mean = s["eval"]["mean"].get<double>();
    walls.push_back(wall);
    evals.push_back(mean);
    reached += mean >= 475 ? 1 : 0;
    nlohmann::json line = {{"bench", "rl/dqn_cartpole_sb3_zoo"},
                           {"seed", seed},
                           {"wall_s", wall},
                           {"env_steps", s["env_steps"]},
                           {"gradient_steps", s["updates"]},
                           {"env_steps_per_s", s["env_steps"].get<double>() / wall},
                           {"eval_mean", mean},
                           {"eval_std", s["eval"]["std"]},
                           {"eval_episodes", s["eval"]["episodes"]},
                           {"sb3_2_2_1_openblas_wall_s", kSb3ZooDqnSeconds},
                           {"speedup_vs_sb3", kSb3ZooDqnSeconds / wall}};
    const nlohmann::json& d = s.at("config").at("dqn");
    add_flops(
        line,
        dqn_update_flops(d.at("batch_size").get<int>(), mlp_macs(4, hidden_of(d.at("net")), 2),
                         d.at("double_dqn").get<bool>()),
        s, a.peak_gflops);
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
    if (!a.keep) fs::remove_all(req.out_dir);
  }
  std::sort(walls.begin(), walls.end());
  const size_t n = walls.size();
  const double median = n % 2 ? walls[n / 2] : (walls[n / 2 - 1] + walls[n / 2]) / 2;
  const nlohmann::json summary = {{"bench", "rl/dqn_cartpole_sb3_zoo/summary"},
                                  {"seeds", static_cast<int>(n)},
                                  {"median_wall_s", median},
                                  {"speedup_vs_sb3", kSb3ZooDqnSeconds / median},
                                  {"final_evals", evals},
                                  {"seeds_reaching_475", reached}};
  std::printf("%s\n", summary.dump().c_str());
  std::fflush(stdout);
}

void td3_hopper(const BenchArgs& a) {
  TrainRequest req;
  req.algo = "td3";
  req.env_id = "Hopper-v4";
  req.steps = a.td3_steps;
  req.out_dir = scratch_dir("td3");
  req.progress = false;
  // Paper networks (the defaults: 2×100 tanh); 1,000 random steps, then one update per step.
  req.overrides = {"loop.learning_starts=1000", "loop.eval_freq=0", "loop.eval_episodes=1",
                   "run.checkpoint_freq=0"};
  const TrainResult r = run_training(req);
  const auto& s = r.summary;
  const double wall = s["wall_s"].get<double>();
  const nlohmann::json& t = s.at("config").at("td3");
  const int batch = t.at("batch_size").get<int>();
  nlohmann::json line = {{"bench", "rl/td3_hopper_2x100"},
                         {"wall_s", wall},
                         {"env_steps", s["env_steps"]},
                         {"gradient_steps", s["updates"]},
                         {"env_steps_per_s", s["env_steps"].get<double>() / wall},
                         {"batch_size", batch},
                         {"networks", "actor and twin critics 2x100 tanh"}};
  // Hopper-v4: 11 observations, 3 actions; the critics take both.
  add_flops(
      line,
      td3_update_flops(batch, mlp_macs(11, hidden_of(t.at("actor")), 3),
                       mlp_macs(14, hidden_of(t.at("critic")), 1), t.at("policy_delay").get<int>()),
      s, a.peak_gflops);
  std::printf("%s\n", line.dump().c_str());
  std::fflush(stdout);
  if (!a.keep) fs::remove_all(req.out_dir);
}

const CommandRegistrar kBenchRl(90, [](CLI::App& root) {
  CLI::App& bench = command_group(root, "bench", "benchmarks (JSON lines)");
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = bench.add_subcommand("rl", "time the off-policy learners end to end");
  cmd->add_option("--case", a->which, "dqn-cartpole, td3-hopper or all (default)")
      ->check(CLI::IsMember({"dqn-cartpole", "td3-hopper", "all"}));
  cmd->add_option("--dqn-seeds", a->dqn_seeds,
                  "seeds 0 … N−1 of the DQN workload, one run each (default 5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--td3-steps", a->td3_steps, "environment steps of the TD3 run (default 12000)");
  cmd->add_flag("--keep", a->keep, "keep the run folders (printed paths under the temp dir)");
  cmd->callback([a] {
    a->peak_gflops = measure_gemm_peak_gflops();
    if (a->which == "dqn-cartpole" || a->which == "all") dqn_cartpole(*a);
    if (a->which == "td3-hopper" || a->which == "all") td3_hopper(*a);
  });
});

}  // namespace
}  // namespace gairl::app
