// End-to-end check of forward, MSE, backward and Adam together: the paper's 2×100 tanh network
// fits a smooth 2-D function, and the same seed gives bitwise-identical weights.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "gairl/nn/losses.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/optim.h"

namespace gairl {
namespace {

constexpr int kSteps = 600;           // full-batch Adam steps
constexpr int kTrain = 256;           // training points, uniform on [-2, 2]²
constexpr float kMaxTestMse = 2e-3f;  // target variance is ≈ 0.19, so R² > 0.99

float target(float x, float y) { return std::sin(x) * std::cos(y); }

struct FitResult {
  Vec params;
  float train_mse = 0;
  float test_mse = 0;
};

FitResult fit(uint64_t seed) {
  Rng rng(seed);
  MlpConfig c;
  c.sizes = {2, 100, 100, 1};
  c.hidden = Activation::kTanh;
  Mlp net(c, rng);
  Mat X(2, kTrain), Y(1, kTrain);
  for (int j = 0; j < kTrain; ++j) {
    X(0, j) = float(rng.uniform(-2, 2));
    X(1, j) = float(rng.uniform(-2, 2));
    Y(0, j) = target(X(0, j), X(1, j));
  }
  Adam adam(net.num_params(), AdamConfig{.lr = 3e-3f});
  MlpCache cache;
  Mat dY;
  FitResult r;
  for (int step = 0; step < kSteps; ++step) {
    r.train_mse = mse_loss(net.forward_batch(X, cache), Y, &dY);
    net.backward(cache, dY);
    adam.step(net);
  }
  // Held-out grid of 21×21 points.
  Mat G(2, 441), T(1, 441);
  for (int i = 0; i < 21; ++i)
    for (int k = 0; k < 21; ++k) {
      G(0, i * 21 + k) = -2.f + 0.2f * float(i);
      G(1, i * 21 + k) = -2.f + 0.2f * float(k);
      T(0, i * 21 + k) = target(G(0, i * 21 + k), G(1, i * 21 + k));
    }
  r.test_mse = mse_loss(net.predict(G), T);
  r.params = net.params();
  return r;
}

// A learning-threshold test, named *Learns* so the ASan pass skips it (250 s there, 0.5 s here).
TEST(MlpFitLearns, TanhNetFitsSinCosAndIsDeterministic) {
  const FitResult a = fit(2024);
  EXPECT_LT(a.test_mse, kMaxTestMse) << "train mse " << a.train_mse;
  const FitResult b = fit(2024);
  ASSERT_EQ(a.params.size(), b.params.size());
  EXPECT_EQ(std::memcmp(a.params.data(), b.params.data(), sizeof(float) * a.params.size()), 0);
  const FitResult c = fit(2025);
  EXPECT_NE(a.params, c.params);
}

}  // namespace
}  // namespace gairl
