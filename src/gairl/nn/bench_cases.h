// The neural-network benchmark cases (the paper's 2×100 tanh network, inputs 4 and 26, outputs 2
// and 6): batch-1 forward, one Adam training step, and the float32 GEMM peak they are compared
// with. Shared by `gairl bench nn` and bench/nn_bench.cc so both measure the same work.
//
// FLOP count of a training step: 3 · 2 · batch · Σ_layers in·out (forward, weight gradient and
// input gradient, each one multiply-add per weight and sample). The input gradient of the first
// layer is not needed and not computed, so this nominal count overstates the work by
// 2 · batch · in · 100 (6 % for input 26, 1 % for input 4); bias, tanh, loss and Adam are not
// counted. The GEMM peak is Eigen's 100×100 by 100×256 float product, 2·100·100·256 FLOP.
#pragma once

#include <string>
#include <vector>

#include "gairl/nn/mlp.h"
#include "gairl/nn/optim.h"

namespace gairl {

// The paper's network: in → 100 → 100 → out, tanh hidden, identity output, torch default init.
MlpConfig paper_mlp_config(int in, int out);

// One input through the network (allocation-free path).
struct ForwardCase {
  ForwardCase(int in, int out, uint64_t seed = 1);
  void run();            // one forward pass
  double flops() const;  // 2 · Σ in·out
  Mlp net;
  Vec x;
  float sink = 0;  // keeps the result observable
};

// Forward + MSE loss + backward + Adam step on a fixed batch.
struct TrainStepCase {
  TrainStepCase(int in, int out, int batch, uint64_t seed = 1);
  void run();
  double flops() const;  // see the file comment
  Mlp net;
  Adam adam;
  MlpCache cache;
  Mat X, target, dY;
  float loss = 0;
};

// C = A·B with A 100×100 and B 100×256 (float32, Eigen, no aliasing).
struct GemmCase {
  GemmCase();
  void run();
  double flops() const { return 2.0 * 100 * 100 * 256; }
  Mat A, B, C;
};

struct NnBenchResult {
  std::string name;        // "forward_b1_in4", "train_b256_in26", "gemm_100x100x256"
  double us = 0;           // microseconds per operation (best trial, see run_nn_benchmarks)
  double gflops = 0;       // flops / time
  double peak_gflops = 0;  // GEMM figure measured in the same run
  double peak_ratio = 0;   // gflops / peak_gflops
};

// The float32 GEMM peak (GemmCase's GFLOP/s, fastest trial over `seconds`): what the other
// benchmarks' peak_ratio divides by, measured in the same process.
double measure_gemm_peak_gflops(double seconds = 0.5);

// Times every case. Each case runs trials of a fixed number of operations (about 2 ms each) for
// `seconds_per_case`; the fastest trial counts, which on a shared machine is the best estimate of
// the uncontended time. The GEMM peak is measured first, the same way.
std::vector<NnBenchResult> run_nn_benchmarks(double seconds_per_case = 0.5);

// {"case": "train_b256_in26", "us": 312.4, "gflops": 64.1, "peak_gflops": 93.0, "peak_ratio": 0.69}
std::string to_json_line(const NnBenchResult& r);

}  // namespace gairl
