// Google Benchmark of the nn layer: the paper's 2×100 tanh network (inputs 4 and 26, outputs 2
// and 6), batch-1 forward and one Adam training step (forward + MSE + backward + Adam) at batch 64
// and 256, with GFLOP/s and the ratio to the float32 GEMM peak (Eigen 100×100 by 100×256) that
// BM_GemmPeak measures first in the same run. FLOP counts: see gairl/nn/bench_cases.h.
// Targets: forward ≤ 3 µs; train step at batch 256 ≥ 60 % of the GEMM peak.
#include <benchmark/benchmark.h>

#include <chrono>

#include "gairl/nn/bench_cases.h"

namespace gairl {
namespace {

double g_peak_gflops = 0;  // set by BM_GemmPeak, which is registered (and so runs) first

// Runs `op` for the benchmark loop and sets GFLOP/s (and the peak ratio) from the loop's own
// wall time, so the ratio compares like with like.
template <typename F>
void timed_loop(benchmark::State& state, double flops, F&& op) {
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) op();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double gflops = flops * double(state.iterations()) / s / 1e9;
  state.counters["GFLOP/s"] = gflops;
  if (g_peak_gflops > 0) state.counters["peak_ratio"] = gflops / g_peak_gflops;
}

void BM_GemmPeak(benchmark::State& state) {
  GemmCase g;
  timed_loop(state, g.flops(), [&] {
    g.run();
    benchmark::DoNotOptimize(g.C.data());
  });
  g_peak_gflops = state.counters["GFLOP/s"];
}

void BM_Forward(benchmark::State& state) {
  ForwardCase f(int(state.range(0)), int(state.range(1)));
  timed_loop(state, f.flops(), [&] { f.run(); });
  benchmark::DoNotOptimize(f.sink);
}

void BM_TrainStep(benchmark::State& state) {
  TrainStepCase t(int(state.range(0)), int(state.range(1)), int(state.range(2)));
  timed_loop(state, t.flops(), [&] {
    t.run();
    benchmark::DoNotOptimize(t.loss);
  });
}

BENCHMARK(BM_GemmPeak)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Forward)
    ->ArgNames({"in", "out"})
    ->Args({4, 2})
    ->Args({26, 6})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrainStep)
    ->ArgNames({"in", "out", "batch"})
    ->Args({4, 2, 64})
    ->Args({4, 2, 256})
    ->Args({26, 6, 64})
    ->Args({26, 6, 256})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gairl

BENCHMARK_MAIN();
