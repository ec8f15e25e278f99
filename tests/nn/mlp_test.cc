// Mlp: layout, initialisers, forward passes, and finite-difference checks of backward and JVP on
// random shapes (double precision).
#include "gairl/nn/mlp.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gradcheck.h"

namespace gairl {
namespace {

using gradcheck::kGradTol;

MlpConfig paper_net(int in, int out) {
  MlpConfig c;
  c.sizes = {in, 100, 100, out};
  c.hidden = Activation::kTanh;
  return c;
}

TEST(MlpTest, LayoutIsTorchParametersOrder) {
  MlpConfig c;
  c.sizes = {3, 4, 2};
  Mlp net(c);
  EXPECT_EQ(net.num_layers(), 2);
  EXPECT_EQ(net.num_params(), 3 * 4 + 4 + 4 * 2 + 2);
  EXPECT_EQ(net.weight_offset(0), 0);
  EXPECT_EQ(net.bias_offset(0), 12);
  EXPECT_EQ(net.weight_offset(1), 16);
  EXPECT_EQ(net.bias_offset(1), 24);
  // W is [out, in] row-major: element (i, j) sits at offset i·in + j.
  net.params().setLinSpaced(0.f, float(net.num_params() - 1));
  EXPECT_EQ(net.weight(0)(1, 2), 1 * 3 + 2);
  EXPECT_EQ(net.bias(0)(3), 15);
  EXPECT_EQ(net.weight(1)(1, 0), 16 + 4);
  // Views alias the flat buffer.
  net.weight(1)(0, 0) = -7.f;
  EXPECT_EQ(net.params()(16), -7.f);
  net.bias_grad(1)(1) = 3.f;
  EXPECT_EQ(net.grads()(25), 3.f);
  EXPECT_EQ(net.describe(), "Mlp 3-4-2 (hidden tanh, output identity)");
  EXPECT_EQ(net.torch_module(), "nn.Sequential(nn.Linear(3, 4), nn.Tanh(), nn.Linear(4, 2))");
}

TEST(MlpTest, BadConfigAndShapesThrow) {
  MlpConfig c;
  c.sizes = {4};
  EXPECT_THROW(Mlp{c}, ConfigError);
  c.sizes = {4, 0, 2};
  EXPECT_THROW(Mlp{c}, ConfigError);
  c.sizes = {4, 2};
  c.output_scale = 0.f;
  EXPECT_THROW(Mlp{c}, ConfigError);
  c.output_scale = 1.f;
  Mlp net(c);
  try {
    net.forward(Vec::Zero(5));
    FAIL();
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("expected 4"), std::string::npos);
  }
  MlpCache cache;
  EXPECT_THROW(net.forward_batch(Mat::Zero(3, 8), cache), ShapeError);
  EXPECT_THROW(net.backward(cache, Mat::Zero(2, 8)), InvalidState);  // no forward yet
  net.forward_batch(Mat::Zero(4, 8), cache);
  try {
    net.backward(cache, Mat::Zero(2, 7));
    FAIL();
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("2x7"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("2x8"), std::string::npos);
  }
  EXPECT_THROW(net.set_params(Vec::Zero(3)), ShapeError);
  Mat jv;
  EXPECT_THROW(net.jvp(cache, Vec::Zero(3), jv), ShapeError);
  Mlp empty;
  EXPECT_THROW(empty.forward(Vec::Zero(1)), InvalidState);
}

TEST(MlpTest, TorchDefaultInitBoundsAndDeterminism) {
  Rng rng(1);
  Mlp a(paper_net(26, 6), rng);
  const float bound0 = 1.f / std::sqrt(26.f), bound1 = 1.f / std::sqrt(100.f);
  EXPECT_LE(a.weight(0).cwiseAbs().maxCoeff(), bound0);
  EXPECT_LE(a.bias(0).cwiseAbs().maxCoeff(), bound0);
  EXPECT_LE(a.weight(1).cwiseAbs().maxCoeff(), bound1);
  // Uniform on ±b has standard deviation b/√3.
  const float sd = std::sqrt(a.weight(1).array().square().mean());
  EXPECT_NEAR(sd, bound1 / std::sqrt(3.f), 0.05f * bound1);
  Rng rng2(1);
  Mlp b(paper_net(26, 6), rng2);
  EXPECT_EQ(a.params(), b.params());
  Rng rng3(2);
  Mlp c(paper_net(26, 6), rng3);
  EXPECT_NE(a.params(), c.params());
}

TEST(MlpTest, XavierAndOrthogonalInit) {
  MlpConfig c;
  c.sizes = {30, 50, 10};
  c.init = InitScheme::kXavierUniform;
  c.init_gain = 2.f;
  Rng rng(3);
  Mlp x(c, rng);
  const float bound = 2.f * std::sqrt(6.f / 80.f);
  EXPECT_LE(x.weight(0).cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(x.weight(0).cwiseAbs().maxCoeff(), 0.9f * bound);
  EXPECT_EQ(x.bias(0).cwiseAbs().maxCoeff(), 0.f);

  c.init = InitScheme::kOrthogonal;
  c.init_gain = 1.5f;
  Mlp o(c, rng);
  // Layer 0 is [50, 30]: orthonormal columns times the gain. Layer 1 is [10, 50]: rows.
  const Eigen::MatrixXf w0 = o.weight(0), w1 = o.weight(1);
  EXPECT_TRUE((w0.transpose() * w0).isApprox(2.25f * Eigen::MatrixXf::Identity(30, 30), 1e-5f));
  EXPECT_TRUE((w1 * w1.transpose()).isApprox(2.25f * Eigen::MatrixXf::Identity(10, 10), 1e-5f));
  o.init_layer(1, InitScheme::kOrthogonal, 0.01, rng);
  const Eigen::MatrixXf w1b = o.weight(1);
  EXPECT_TRUE((w1b * w1b.transpose()).isApprox(1e-4f * Eigen::MatrixXf::Identity(10, 10), 1e-4f));
}

TEST(MlpTest, SingleAndBatchForwardAgreeWithHandComputation) {
  MlpConfig c;
  c.sizes = {2, 2, 1};
  c.hidden = Activation::kRelu;
  c.output = Activation::kTanh;
  c.output_scale = 3.f;
  Mlp net(c);
  net.weight(0) << 1.f, -1.f, 0.5f, 2.f;
  net.bias(0) << 0.f, -1.f;
  net.weight(1) << 2.f, -0.5f;
  net.bias(1) << 0.25f;
  Vec x(2);
  x << 1.f, 3.f;
  // h = relu([1−3, 0.5+6−1]) = [0, 5.5]; y = 3·tanh(−2.75 + 0.25)
  const float expect = 3.f * std::tanh(-2.5f);
  EXPECT_NEAR(net.forward(x)(0), expect, 1e-6f);
  Mat X(2, 3);
  X << 1.f, 0.f, -1.f, 3.f, 0.f, 2.f;
  MlpCache cache;
  const Mat& Y = net.forward_batch(X, cache);
  ASSERT_EQ(Y.rows(), 1);
  ASSERT_EQ(Y.cols(), 3);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(Y(0, j), net.forward(X.col(j))(0), 1e-6f);
  EXPECT_EQ(net.predict(X), Y);
  EXPECT_EQ(cache.input(), X);
  MlpWorkspace ws;
  EXPECT_NEAR(net.forward(x, ws)(0), expect, 1e-6f);
}

TEST(MlpTest, FloatAndDoubleNetworksAgree) {
  Rng rng(11);
  Mlp f(paper_net(26, 6), rng);
  MlpD d = f.cast<double>();
  Rng xr(12);
  MatD X = gradcheck::random_matrix(26, 16, xr);
  MlpCache cf;
  MlpCacheD cd;
  const Mat Yf = f.forward_batch(X.cast<float>(), cf);
  const MatD& Yd = d.forward_batch(X, cd);
  EXPECT_LT((Yf.cast<double>() - Yd).cwiseAbs().maxCoeff(), 1e-5);
}

// Random architectures: every activation as hidden and output, with and without a scale.
struct Arch {
  MlpConfig config;
  int batch;
};

std::vector<Arch> random_archs(Rng& rng) {
  std::vector<Arch> out;
  const Activation acts[] = {Activation::kIdentity, Activation::kTanh, Activation::kRelu};
  for (Activation hidden : acts)
    for (Activation output : acts) {
      Arch a;
      a.config.sizes.push_back(1 + rng.integer(6));
      const int depth = 1 + rng.integer(3);  // 0–2 hidden layers
      for (int l = 1; l < depth; ++l) a.config.sizes.push_back(1 + rng.integer(7));
      a.config.sizes.push_back(1 + rng.integer(4));
      a.config.hidden = hidden;
      a.config.output = output;
      a.config.output_scale = rng.bernoulli(0.5) ? 1.f : float(rng.uniform(0.5, 3.0));
      a.batch = 1 + rng.integer(5);
      out.push_back(a);
    }
  return out;
}

TEST(MlpTest, BackwardMatchesFiniteDifferences) {
  Rng rng(21);
  for (const Arch& arch : random_archs(rng)) {
    MlpD net(arch.config, rng);
    const int in = net.input_size(), out = net.output_size(), B = arch.batch;
    const MatD X = gradcheck::random_matrix(in, B, rng);
    const MatD W = gradcheck::random_matrix(out, B, rng);  // L = Σ W ⊙ Y, so dL/dY = W
    MlpCacheD cache;
    net.forward_batch(X, cache);
    MatD dX;
    net.backward(cache, W, GradMode::kOverwrite, &dX);
    const Eigen::VectorXd theta = net.params();
    auto loss_params = [&](const Eigen::VectorXd& p) {
      MlpD n2 = net;
      n2.set_params(p);
      return (W.array() * n2.predict(X).array()).sum();
    };
    auto loss_input = [&](const Eigen::VectorXd& x) {
      return (W.array() * net.predict(gradcheck::unflat(x, in, B)).array()).sum();
    };
    const Eigen::VectorXd g_num = gradcheck::numeric_gradient(loss_params, theta);
    const Eigen::VectorXd dx_num = gradcheck::numeric_gradient(loss_input, gradcheck::flat(X));
    EXPECT_LT(gradcheck::max_rel_error(net.grads(), g_num), kGradTol) << net.describe();
    EXPECT_LT(gradcheck::max_rel_error(gradcheck::flat(dX), dx_num), kGradTol) << net.describe();

    // input_gradient gives the same dX without touching grads; accumulate adds.
    MatD dX2;
    const Eigen::VectorXd g1 = net.grads();
    net.input_gradient(cache, W, dX2);
    EXPECT_EQ(dX2, dX);
    EXPECT_EQ(Eigen::VectorXd(net.grads()), g1);
    net.backward(cache, W, GradMode::kAccumulate);
    EXPECT_LT(gradcheck::max_rel_error(net.grads(), 2 * g1), 1e-12);
    Eigen::VectorXd ext = Eigen::VectorXd::Zero(net.num_params());
    net.backward_into(cache, W, ext, GradMode::kOverwrite);
    EXPECT_EQ(ext, g1);
  }
}

TEST(MlpTest, JvpMatchesFiniteDifferencesAndBackward) {
  Rng rng(31);
  for (const Arch& arch : random_archs(rng)) {
    MlpD net(arch.config, rng);
    const int in = net.input_size(), out = net.output_size(), B = arch.batch;
    const MatD X = gradcheck::random_matrix(in, B, rng);
    const Eigen::VectorXd v = gradcheck::flat(gradcheck::random_matrix(net.num_params(), 1, rng));
    MlpCacheD cache;
    net.forward_batch(X, cache);
    MatD jv;
    net.jvp(cache, v, jv);
    // d/dh Y(θ + h v) at h = 0, one scalar direction per output entry.
    const double h = 1e-6;
    MlpD plus = net, minus = net;
    plus.set_params(net.params() + h * v);
    minus.set_params(net.params() - h * v);
    const MatD num = (plus.predict(X) - minus.predict(X)) / (2 * h);
    EXPECT_LT(gradcheck::max_rel_error(gradcheck::flat(jv), gradcheck::flat(num)), kGradTol)
        << net.describe();
    // <u, J v> = <Jᵀ u, v>.
    const MatD u = gradcheck::random_matrix(out, B, rng);
    net.backward(cache, u);
    const double lhs = (u.array() * jv.array()).sum(), rhs = net.grads().dot(v);
    EXPECT_NEAR(lhs, rhs, 1e-10 * std::max(1.0, std::abs(lhs))) << net.describe();
  }
}

TEST(MlpTest, TwoPassesInFlightKeepTheirOwnState) {
  Rng rng(41);
  MlpConfig c = paper_net(3, 2);
  MlpD net(c, rng);
  const MatD Xa = gradcheck::random_matrix(3, 4, rng), Xb = gradcheck::random_matrix(3, 6, rng);
  const MatD Wa = gradcheck::random_matrix(2, 4, rng), Wb = gradcheck::random_matrix(2, 6, rng);
  MlpCacheD ca, cb;
  net.forward_batch(Xa, ca);
  net.forward_batch(Xb, cb);
  net.backward(ca, Wa);
  const Eigen::VectorXd ga = net.grads();
  net.backward(cb, Wb, GradMode::kAccumulate);
  // The same as one pass over the concatenated batch.
  MatD X(3, 10), W(2, 10);
  X << Xa, Xb;
  W << Wa, Wb;
  MlpCacheD call;
  net.forward_batch(X, call);
  Eigen::VectorXd gall(net.num_params());
  net.backward_into(call, W, gall, GradMode::kOverwrite);
  EXPECT_LT(gradcheck::max_rel_error(net.grads(), gall), 1e-12);
  EXPECT_GT((ga - gall).norm(), 1e-6);
}

}  // namespace
}  // namespace gairl
