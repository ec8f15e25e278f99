// Activation functions: values, names and finite-difference checks of their backward passes.
#include "gairl/nn/activation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gairl/nn/init.h"
#include "gradcheck.h"

namespace gairl {
namespace {

using gradcheck::kGradTol;

TEST(ActivationTest, ValuesMatchDefinitions) {
  MatD z(1, 4);
  z << -2.0, -0.0, 0.5, 3.0;
  MatD y;
  activate(Activation::kRelu, z, y);
  EXPECT_EQ(y(0), 0.0);
  EXPECT_EQ(y(1), 0.0);
  EXPECT_EQ(y(2), 0.5);
  EXPECT_EQ(y(3), 3.0);
  activate(Activation::kTanh, z, y);
  EXPECT_NEAR(y(0), std::tanh(-2.0), 1e-15);
  EXPECT_NEAR(y(3), std::tanh(3.0), 1e-15);
  activate(Activation::kIdentity, z, y);
  EXPECT_EQ(y, z);
  // float tanh (Eigen's vectorised approximation) stays within a few ulps.
  Mat zf = Vec::LinSpaced(101, -6.f, 6.f).transpose(), yf;
  activate(Activation::kTanh, zf, yf);
  for (Eigen::Index i = 0; i < zf.size(); ++i)
    EXPECT_NEAR(yf(i), std::tanh(double(zf(i))), 1e-6) << zf(i);
}

TEST(ActivationTest, NamesRoundTrip) {
  for (Activation a : {Activation::kIdentity, Activation::kTanh, Activation::kRelu})
    EXPECT_EQ(parse_activation(activation_name(a)), a);
  EXPECT_EQ(activation_torch_module(Activation::kRelu), "ReLU");
  EXPECT_EQ(activation_torch_module(Activation::kTanh), "Tanh");
  EXPECT_FALSE(parse_activation("sigmoid").has_value());
  EXPECT_NEAR(activation_gain(Activation::kTanh), 5.0 / 3.0, 1e-15);
}

TEST(ActivationTest, BackwardMatchesFiniteDifferences) {
  Rng rng(7);
  for (Activation a : {Activation::kIdentity, Activation::kTanh, Activation::kRelu}) {
    MatD z = gradcheck::random_matrix(5, 3, rng, 1.5);
    // Keep relu's kink out of the difference stencil.
    for (Eigen::Index i = 0; i < z.size(); ++i)
      if (std::abs(z(i)) < 1e-3) z(i) = 0.5;
    const MatD w = gradcheck::random_matrix(5, 3, rng);
    auto f = [&](const Eigen::VectorXd& zv) {
      MatD y;
      activate(a, gradcheck::unflat(zv, 5, 3), y);
      return (w.array() * y.array()).sum();
    };
    MatD y, dz;
    activate(a, z, y);
    activation_backward(a, y, w, dz);
    const Eigen::VectorXd num = gradcheck::numeric_gradient(f, gradcheck::flat(z));
    EXPECT_LT(gradcheck::max_rel_error(gradcheck::flat(dz), num), kGradTol) << activation_name(a);
  }
}

TEST(ActivationTest, ReluGradientIsZeroAtZeroAsInTorch) {
  MatD y = MatD::Zero(1, 2), dy = MatD::Ones(1, 2), dz;
  activation_backward(Activation::kRelu, y, dy, dz);
  EXPECT_EQ(dz(0), 0.0);
}

}  // namespace
}  // namespace gairl
