// gairl bench nn: times the paper's 2×100 tanh network (batch-1 forward, one Adam training step at
// batch 64 and 256) against the float32 GEMM peak of the same run; one JSON line per case.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/nn/bench_cases.h"

namespace gairl::app {
namespace {

struct BenchNnArgs {
  double seconds = 0.5;  // timing budget per case
};

const CommandRegistrar kBenchNn(80, [](CLI::App& root) {
  CLI::App& bench = command_group(root, "bench", "Benchmarks: print figures as JSON lines");
  auto a = std::make_shared<BenchNnArgs>();
  CLI::App* cmd = bench.add_subcommand(
      "nn", "time the 2x100 tanh MLP (forward, Adam train step) against the GEMM peak");
  cmd->add_option("--seconds", a->seconds, "timing budget per case in seconds (default 0.5)")
      ->check(CLI::PositiveNumber);
  cmd->callback([a] {
    for (const NnBenchResult& r : run_nn_benchmarks(a->seconds))
      std::printf("%s\n", to_json_line(r).c_str());
  });
});

}  // namespace
}  // namespace gairl::app
