// Benchmark cases of the nn layer and the best-trial timer behind `gairl bench nn`.
#include "gairl/nn/bench_cases.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gairl/nn/losses.h"

namespace gairl {

MlpConfig paper_mlp_config(int in, int out) {
  MlpConfig c;
  c.sizes = {in, 100, 100, out};
  c.hidden = Activation::kTanh;
  c.output = Activation::kIdentity;
  return c;
}

namespace {

double weight_macs(const Mlp& net) {
  double m = 0;
  for (int l = 0; l < net.num_layers(); ++l) m += double(net.sizes()[l]) * net.sizes()[l + 1];
  return m;
}

Mat uniform_matrix(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = float(rng.uniform(-1, 1));
  return m;
}

}  // namespace

ForwardCase::ForwardCase(int in, int out, uint64_t seed) : net(paper_mlp_config(in, out)) {
  Rng rng(seed);
  net.init(rng);
  x = uniform_matrix(in, 1, rng);
}

void ForwardCase::run() { sink += net.forward(x)(0); }

double ForwardCase::flops() const { return 2.0 * weight_macs(net); }

TrainStepCase::TrainStepCase(int in, int out, int batch, uint64_t seed)
    : net(paper_mlp_config(in, out)), adam(net.num_params()) {
  Rng rng(seed);
  net.init(rng);
  X = uniform_matrix(in, batch, rng);
  target = uniform_matrix(out, batch, rng);
}

void TrainStepCase::run() {
  loss = mse_loss(net.forward_batch(X, cache), target, &dY);
  net.backward(cache, dY);
  adam.step(net);
}

double TrainStepCase::flops() const { return 3.0 * 2.0 * double(X.cols()) * weight_macs(net); }

GemmCase::GemmCase() {
  Rng rng(3);
  A = uniform_matrix(100, 100, rng);
  B = uniform_matrix(100, 256, rng);
  C = Mat::Zero(100, 256);
}

void GemmCase::run() { C.noalias() = A * B; }

namespace {

// Microseconds per operation of the fastest trial.
template <typename F>
double best_us(F&& op, double seconds) {
  using Clock = std::chrono::steady_clock;
  // Calibrate: operations per ~2 ms trial.
  op();
  int per_trial = 1;
  for (;;) {
    const auto t0 = Clock::now();
    for (int i = 0; i < per_trial; ++i) op();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s > 2e-3 || per_trial > (1 << 24)) break;
    per_trial *= 2;
  }
  double best = 1e300;
  const auto start = Clock::now();
  int trials = 0;
  while (trials < 5 || std::chrono::duration<double>(Clock::now() - start).count() < seconds) {
    const auto t0 = Clock::now();
    for (int i = 0; i < per_trial; ++i) op();
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    best = std::min(best, us / per_trial);
    ++trials;
  }
  return best;
}

NnBenchResult result(std::string name, double us, double flops, double peak) {
  NnBenchResult r;
  r.name = std::move(name);
  r.us = us;
  r.gflops = flops / (us * 1e3);
  r.peak_gflops = peak;
  r.peak_ratio = peak > 0 ? r.gflops / peak : 0;
  return r;
}

}  // namespace

double measure_gemm_peak_gflops(double seconds) {
  GemmCase gemm;
  return gemm.flops() / (best_us([&] { gemm.run(); }, seconds) * 1e3);
}

std::vector<NnBenchResult> run_nn_benchmarks(double seconds_per_case) {
  std::vector<NnBenchResult> out;
  const double peak = measure_gemm_peak_gflops(seconds_per_case);
  const double gemm_flops = GemmCase().flops();
  out.push_back(result("gemm_100x100x256", gemm_flops / (peak * 1e3), gemm_flops, peak));
  const int ins[] = {4, 26}, outs[] = {2, 6};
  for (int k = 0; k < 2; ++k) {
    ForwardCase f(ins[k], outs[k]);
    const double us = best_us([&] { f.run(); }, seconds_per_case);
    out.push_back(result(fmt::format("forward_b1_in{}", ins[k]), us, f.flops(), peak));
  }
  for (int k = 0; k < 2; ++k)
    for (int batch : {64, 256}) {
      TrainStepCase t(ins[k], outs[k], batch);
      const double us = best_us([&] { t.run(); }, seconds_per_case);
      out.push_back(result(fmt::format("train_b{}_in{}", batch, ins[k]), us, t.flops(), peak));
    }
  return out;
}

std::string to_json_line(const NnBenchResult& r) {
  return fmt::format(
      "{{\"case\": \"{}\", \"us\": {:.3f}, \"gflops\": {:.2f}, \"peak_gflops\": {:.2f}, "
      "\"peak_ratio\": {:.3f}}}",
      r.name, r.us, r.gflops, r.peak_gflops, r.peak_ratio);
}

}  // namespace gairl
