// Losses and distribution terms: values against hand-computed numbers, finite-difference checks
// of every gradient in double precision, numerical stability, and shape errors.
#include "gairl/nn/losses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "gairl/core/error.h"
#include "gradcheck.h"

namespace gairl {
namespace {

using gradcheck::flat;
using gradcheck::kGradTol;
using gradcheck::max_rel_error;
using gradcheck::numeric_gradient;
using gradcheck::random_matrix;
using gradcheck::unflat;
using Fn = std::function<double(const Eigen::VectorXd&)>;

void expect_grad(const Fn& f, const MatD& at, const MatD& analytic, const char* what) {
  EXPECT_LT(max_rel_error(flat(analytic), numeric_gradient(f, flat(at))), kGradTol) << what;
}

TEST(LossesTest, MseValueAndGradient) {
  MatD p(2, 2), t(2, 2), g;
  p << 1, 2, 3, 4;
  t << 0, 2, 5, 3;
  EXPECT_DOUBLE_EQ(mse_loss(p, t, &g), (1.0 + 0 + 4 + 1) / 4);
  EXPECT_DOUBLE_EQ(g(0, 0), 2.0 * 1 / 4);
  Rng rng(1);
  const MatD P = random_matrix(3, 5, rng), T = random_matrix(3, 5, rng);
  mse_loss(P, T, &g);
  expect_grad([&](const Eigen::VectorXd& v) { return mse_loss<double>(unflat(v, 3, 5), T); }, P, g,
              "mse");
  Mat pf = P.cast<float>(), tf = T.cast<float>();
  EXPECT_NEAR(mse_loss(pf, tf), mse_loss(P, T), 1e-6);
  EXPECT_THROW(mse_loss(pf, Mat(3, 4)), ShapeError);
}

TEST(LossesTest, HuberIsSmoothL1WithDeltaOne) {
  MatD p(1, 3), t = MatD::Zero(1, 3), g;
  p << 0.5, -2.0, 3.0;
  // 0.5·0.25, 2 − 0.5, 3 − 0.5, averaged (torch.nn.SmoothL1Loss()).
  EXPECT_DOUBLE_EQ(huber_loss(p, t, &g), (0.125 + 1.5 + 2.5) / 3);
  EXPECT_DOUBLE_EQ(g(0), 0.5 / 3);
  EXPECT_DOUBLE_EQ(g(1), -1.0 / 3);
  EXPECT_DOUBLE_EQ(g(2), 1.0 / 3);
  Rng rng(2);
  MatD P = random_matrix(4, 6, rng, 2.0), T = random_matrix(4, 6, rng);
  for (double delta : {1.0, 0.7}) {
    for (Eigen::Index i = 0; i < P.size(); ++i)  // keep |d| away from the switch point
      if (std::abs(std::abs(P(i) - T(i)) - delta) < 1e-3) P(i) += 0.1;
    huber_loss(P, T, &g, delta);
    expect_grad(
        [&](const Eigen::VectorXd& v) {
          return huber_loss<double>(unflat(v, 4, 6), T, nullptr, delta);
        },
        P, g, "huber");
  }
}

TEST(LossesTest, BceWithLogitsIsStableAndCorrect) {
  MatD x(1, 4), y(1, 4), g;
  x << 0.0, 2.0, -800.0, 800.0;
  y << 1.0, 0.0, 1.0, 0.0;
  // −log σ(0) = log 2; −log(1−σ(2)) = 2 + log(1+e^−2); the extreme ones cost |x| each.
  const double expect = (std::log(2.0) + 2.0 + std::log1p(std::exp(-2.0)) + 800 + 800) / 4;
  EXPECT_NEAR(bce_with_logits_loss(x, y, &g), expect, 1e-12);
  EXPECT_TRUE(g.allFinite());
  EXPECT_NEAR(g(2), -1.0 / 4, 1e-12);
  EXPECT_NEAR(g(3), 1.0 / 4, 1e-12);
  Mat xf = x.cast<float>(), yf = y.cast<float>(), gf;
  EXPECT_NEAR(bce_with_logits_loss(xf, yf, &gf), expect, 1e-3);
  EXPECT_TRUE(gf.allFinite());
  Rng rng(3);
  const MatD X = random_matrix(2, 7, rng, 3.0);
  MatD Y(2, 7);
  for (Eigen::Index i = 0; i < Y.size(); ++i) Y(i) = rng.uniform();
  bce_with_logits_loss(X, Y, &g);
  expect_grad(
      [&](const Eigen::VectorXd& v) { return bce_with_logits_loss<double>(unflat(v, 2, 7), Y); }, X,
      g, "bce");
  EXPECT_NEAR(sigmoid(-1000.0), 0.0, 1e-300);
  EXPECT_DOUBLE_EQ(sigmoid(0.0), 0.5);
}

TEST(LossesTest, LogSoftmaxAndCrossEntropy) {
  MatD z(3, 2);
  z << 1000, 1, 1001, 2, 999, 3;  // column 0 would overflow a naive exp
  MatD lp;
  log_softmax(z, lp);
  EXPECT_TRUE(lp.allFinite());
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(lp.col(j).array().exp().sum(), 1.0, 1e-12);
  EXPECT_NEAR(lp(1, 0), -std::log(1 + std::exp(-1.0) + std::exp(-2.0)), 1e-12);
  const std::vector<int> labels = {1, 2};
  MatD g;
  const double ce = cross_entropy_loss(z, labels, &g);
  EXPECT_NEAR(ce, -(lp(1, 0) + lp(2, 1)) / 2, 1e-12);
  Rng rng(4);
  const MatD Z = random_matrix(4, 5, rng, 2.0);
  const std::vector<int> lab = {0, 3, 1, 1, 2};
  cross_entropy_loss(Z, lab, &g);
  expect_grad(
      [&](const Eigen::VectorXd& v) { return cross_entropy_loss<double>(unflat(v, 4, 5), lab); }, Z,
      g, "cross_entropy");
  EXPECT_THROW(cross_entropy_loss(Z, std::vector<int>{0, 1}), ShapeError);
  EXPECT_THROW(cross_entropy_loss(Z, std::vector<int>{0, 1, 4, 0, 0}), ShapeError);
}

TEST(LossesTest, CategoricalLogProbEntropyKl) {
  Rng rng(5);
  const int K = 4, B = 6;
  const MatD Z = random_matrix(K, B, rng, 1.5), Zold = random_matrix(K, B, rng, 1.5);
  const std::vector<int> acts = {0, 3, 2, 1, 1, 0};
  const MatD wrow = random_matrix(1, B, rng);
  const RowVecD w = wrow.row(0);
  auto weighted = [&](auto fn) {
    return [&, fn](const Eigen::VectorXd& v) {
      RowVecD r;
      fn(unflat(v, K, B), r);
      return r.dot(w);
    };
  };
  RowVecD logp, h, kl;
  MatD g;
  categorical_log_prob(Z, acts, logp);
  MatD lp;
  log_softmax(Z, lp);
  EXPECT_DOUBLE_EQ(logp(1), lp(3, 1));
  categorical_log_prob_backward(Z, acts, w, g);
  expect_grad(weighted([&](const MatD& m, RowVecD& r) { categorical_log_prob(m, acts, r); }), Z, g,
              "categorical_log_prob");

  categorical_entropy(Z, h);
  const Eigen::ArrayXd p0 = lp.col(0).array().exp();
  EXPECT_NEAR(h(0), -(p0 * p0.log()).sum(), 1e-12);
  MatD uniform = MatD::Zero(K, 1);
  RowVecD hu;
  categorical_entropy(uniform, hu);
  EXPECT_NEAR(hu(0), std::log(double(K)), 1e-12);
  categorical_entropy_backward(Z, w, g);
  expect_grad(weighted([](const MatD& m, RowVecD& r) { categorical_entropy(m, r); }), Z, g,
              "categorical_entropy");

  categorical_kl(Zold, Z, kl);
  EXPECT_GT(kl.minCoeff(), 0.0);
  categorical_kl(Z, Z, kl);
  EXPECT_NEAR(kl.cwiseAbs().maxCoeff(), 0.0, 1e-12);
  categorical_kl_backward(Zold, Z, w, g);
  expect_grad(weighted([&](const MatD& m, RowVecD& r) { categorical_kl(Zold, m, r); }), Z, g,
              "categorical_kl");
}

TEST(LossesTest, GaussianLogProbValueAndGradients) {
  // One dimension by hand: N(1, 2²) at x = 2.
  MatD mu(1, 1), ls(1, 1), x(1, 1);
  mu << 1;
  ls << std::log(2.0);
  x << 2;
  RowVecD lp;
  gaussian_log_prob(mu, ls, x, lp);
  EXPECT_NEAR(lp(0), -0.5 * 0.25 - std::log(2.0) - 0.5 * std::log(2 * std::numbers::pi), 1e-12);

  Rng rng(6);
  const int D = 3, B = 5;
  const MatD M = random_matrix(D, B, rng), X = random_matrix(D, B, rng);
  const RowVecD w = random_matrix(1, B, rng).row(0);
  for (int cols : {B, 1}) {  // per-sample and state-independent log-std
    const MatD LS = random_matrix(D, cols, rng, 0.5);
    MatD dm, dls, dx;
    gaussian_log_prob_backward(M, LS, X, w, &dm, &dls, &dx);
    auto f = [&](const MatD& m, const MatD& l, const MatD& xx) {
      RowVecD r;
      gaussian_log_prob(m, l, xx, r);
      return r.dot(w);
    };
    expect_grad([&](const Eigen::VectorXd& v) { return f(unflat(v, D, B), LS, X); }, M, dm,
                "gaussian_log_prob dmean");
    expect_grad([&](const Eigen::VectorXd& v) { return f(M, unflat(v, D, cols), X); }, LS, dls,
                "gaussian_log_prob dlog_std");
    expect_grad([&](const Eigen::VectorXd& v) { return f(M, LS, unflat(v, D, B)); }, X, dx,
                "gaussian_log_prob dx");
  }
  EXPECT_THROW(gaussian_log_prob(M, MatD(D, 2), X, lp), ShapeError);
}

TEST(LossesTest, GaussianEntropyAndKl) {
  MatD ls(2, 1);
  ls << 0.0, std::log(3.0);
  RowVecD h;
  gaussian_entropy(ls, 4, h);
  ASSERT_EQ(h.size(), 4);
  EXPECT_NEAR(h(2), std::log(3.0) + 2 * 0.5 * (1 + std::log(2 * std::numbers::pi)), 1e-12);

  Rng rng(7);
  const int D = 2, B = 4;
  const RowVecD w = random_matrix(1, B, rng).row(0);
  for (int cols : {B, 1}) {
    const MatD LS = random_matrix(D, cols, rng, 0.5);
    MatD dls;
    gaussian_entropy_backward(LS, w, dls);
    expect_grad(
        [&](const Eigen::VectorXd& v) {
          RowVecD r;
          gaussian_entropy<double>(unflat(v, D, cols), B, r);
          return r.dot(w);
        },
        LS, dls, "gaussian_entropy");

    const MatD Mo = random_matrix(D, B, rng), Mn = random_matrix(D, B, rng);
    const MatD LSo = random_matrix(D, cols, rng, 0.5);
    RowVecD kl;
    gaussian_kl(Mo, LSo, Mn, LS, kl);
    EXPECT_GT(kl.minCoeff(), 0.0);
    MatD dm, dl;
    gaussian_kl_backward(Mo, LSo, Mn, LS, w, &dm, &dl);
    auto f = [&](const MatD& m, const MatD& l) {
      RowVecD r;
      gaussian_kl(Mo, LSo, m, l, r);
      return r.dot(w);
    };
    expect_grad([&](const Eigen::VectorXd& v) { return f(unflat(v, D, B), LS); }, Mn, dm,
                "gaussian_kl dmean");
    expect_grad([&](const Eigen::VectorXd& v) { return f(Mn, unflat(v, D, cols)); }, LS, dl,
                "gaussian_kl dlog_std");
    gaussian_kl(Mn, LS, Mn, LS, kl);
    EXPECT_NEAR(kl.cwiseAbs().maxCoeff(), 0.0, 1e-12);
  }
  // 1-D by hand: KL(N(0,1) ‖ N(1,2²)) = log 2 + (1 + 1)/8 − 1/2.
  MatD m0 = MatD::Zero(1, 1), l0 = MatD::Zero(1, 1), m1 = MatD::Ones(1, 1), l1(1, 1);
  l1 << std::log(2.0);
  RowVecD kl;
  gaussian_kl(m0, l0, m1, l1, kl);
  EXPECT_NEAR(kl(0), std::log(2.0) + 0.25 - 0.5, 1e-12);
}

}  // namespace
}  // namespace gairl
