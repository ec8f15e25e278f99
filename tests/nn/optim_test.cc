// Optimisers against PyTorch's update formulas evaluated by hand in double precision over several
// steps; state save/load; clipping by global norm; Polyak averaging and hard copies.
#include "gairl/nn/optim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace {

// A fixed sequence of gradients for 3 parameters (mixed signs and scales).
const std::vector<std::vector<double>> kGrads = {
    {0.5, -1.0, 2e-3}, {0.25, 0.75, -4e-3}, {-1.5, 0.5, 1e-3}, {0.1, -0.2, 0.0}};
const std::vector<double> kStart = {1.0, -2.0, 0.5};

Vec to_vec(const std::vector<double>& v) {
  Vec out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out(i) = float(v[i]);
  return out;
}

void expect_close(const Vec& got, const std::vector<double>& want, int step) {
  for (size_t i = 0; i < want.size(); ++i)
    EXPECT_NEAR(got(i), want[i], 2e-6 * std::max(1.0, std::abs(want[i])))
        << "step " << step << " param " << i;
}

TEST(OptimTest, AdamFollowsTorchFormulas) {
  for (double wd : {0.0, 0.1}) {
    AdamConfig c;
    c.lr = 0.01f;
    c.weight_decay = float(wd);
    Adam adam(3, c);
    Vec p = to_vec(kStart);
    std::vector<double> ref = kStart, m(3, 0), v(3, 0);
    for (size_t t = 1; t <= kGrads.size(); ++t) {
      for (int i = 0; i < 3; ++i) {
        const double g = kGrads[t - 1][i] + wd * ref[i];
        m[i] = 0.9 * m[i] + 0.1 * g;
        v[i] = 0.999 * v[i] + 0.001 * g * g;
        const double step_size = 0.01 / (1 - std::pow(0.9, double(t)));
        const double denom = std::sqrt(v[i]) / std::sqrt(1 - std::pow(0.999, double(t))) + 1e-8;
        ref[i] -= step_size * m[i] / denom;
      }
      adam.step(p, to_vec(kGrads[t - 1]));
      expect_close(p, ref, int(t));
      EXPECT_EQ(adam.steps(), int64_t(t));
    }
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(adam.state("exp_avg")(i), m[i], 1e-7);
  }
}

TEST(OptimTest, AdamFirstStepMovesEveryParameterByLr) {
  // m̂ = g and v̂ = g² after one step, so |Δθ| = lr·|g|/(|g| + eps) ≈ lr whatever g's scale.
  Adam adam(3, AdamConfig{.lr = 0.1f});
  Vec p = Vec::Zero(3), g(3);
  g << 1e3f, -1e-3f, 5.f;
  adam.step(p, g);
  EXPECT_NEAR(p(0), -0.1f, 1e-6f);
  EXPECT_NEAR(p(1), 0.1 * 1e-3 / (1e-3 + 1e-8), 1e-7);  // eps is added after the square root
  EXPECT_NEAR(p(2), -0.1f, 1e-6f);
}

void rmsprop_case(bool centered, double momentum, double wd) {
  RmspropConfig c;
  c.lr = 0.01f;
  c.centered = centered;
  c.momentum = float(momentum);
  c.weight_decay = float(wd);
  Rmsprop opt(3, c);
  Vec p = to_vec(kStart);
  std::vector<double> ref = kStart, s(3, 0), ga(3, 0), buf(3, 0);
  for (size_t t = 1; t <= kGrads.size(); ++t) {
    for (int i = 0; i < 3; ++i) {
      const double g = kGrads[t - 1][i] + wd * ref[i];
      s[i] = 0.99 * s[i] + 0.01 * g * g;
      double avg;
      if (centered) {
        ga[i] = 0.99 * ga[i] + 0.01 * g;
        avg = std::sqrt(s[i] - ga[i] * ga[i]) + 1e-8;
      } else {
        avg = std::sqrt(s[i]) + 1e-8;
      }
      if (momentum > 0) {
        buf[i] = momentum * buf[i] + g / avg;
        ref[i] -= 0.01 * buf[i];
      } else {
        ref[i] -= 0.01 * g / avg;
      }
    }
    opt.step(p, to_vec(kGrads[t - 1]));
    expect_close(p, ref, int(t));
  }
}

TEST(OptimTest, RmspropFollowsTorchFormulas) { rmsprop_case(false, 0.0, 0.0); }
TEST(OptimTest, CentredRmspropFollowsTorchFormulas) { rmsprop_case(true, 0.0, 0.0); }
TEST(OptimTest, RmspropWithMomentumAndDecay) {
  rmsprop_case(false, 0.9, 0.01);
  rmsprop_case(true, 0.5, 0.0);
}

TEST(OptimTest, SgdMomentumFollowsTorchFormulas) {
  for (bool nesterov : {false, true}) {
    SgdConfig c;
    c.lr = 0.1f;
    c.momentum = 0.9f;
    c.nesterov = nesterov;
    c.weight_decay = 0.01f;
    Sgd opt(3, c);
    Vec p = to_vec(kStart);
    std::vector<double> ref = kStart, buf(3, 0);
    for (size_t t = 1; t <= kGrads.size(); ++t) {
      for (int i = 0; i < 3; ++i) {
        double g = kGrads[t - 1][i] + 0.01 * ref[i];
        buf[i] = t == 1 ? g : 0.9 * buf[i] + g;  // the first step copies the gradient
        g = nesterov ? g + 0.9 * buf[i] : buf[i];
        ref[i] -= 0.1 * g;
      }
      opt.step(p, to_vec(kGrads[t - 1]));
      expect_close(p, ref, int(t));
    }
  }
  // Plain SGD: θ − lr·g, no state.
  Sgd plain(2, SgdConfig{.lr = 0.5f});
  Vec p(2), g(2);
  p << 1.f, 2.f;
  g << 2.f, -4.f;
  plain.step(p, g);
  EXPECT_FLOAT_EQ(p(0), 0.f);
  EXPECT_FLOAT_EQ(p(1), 4.f);
  EXPECT_TRUE(plain.state().empty());
  EXPECT_THROW(Sgd(2, SgdConfig{.nesterov = true}), ConfigError);
}

TEST(OptimTest, StepOnMlpAndSizeErrors) {
  MlpConfig cfg;
  cfg.sizes = {2, 3, 1};
  Mlp net(cfg);
  net.grads().setOnes();
  Adam adam(net.num_params());
  adam.step(net);
  EXPECT_NEAR(net.params()(0), -1e-3f, 1e-7f);
  Adam wrong(5);
  try {
    wrong.step(net);
    FAIL();
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(std::to_string(net.num_params())), std::string::npos);
  }
}

TEST(OptimTest, StateSaveLoadResumesExactly) {
  RmspropConfig c;
  c.centered = true;
  c.momentum = 0.9f;
  Rmsprop a(3, c);
  Vec p = to_vec(kStart);
  a.step(p, to_vec(kGrads[0]));
  a.step(p, to_vec(kGrads[1]));
  TensorMap saved;
  a.save_state(saved, "opt.");
  ASSERT_EQ(saved.size(), 4u);  // step, square_avg, momentum_buffer, grad_avg
  EXPECT_EQ(saved.at("opt.step").to_i64().front(), 2);
  Rmsprop b(3, c);
  b.load_state(saved, "opt.", "ckpt.safetensors");
  EXPECT_EQ(b.steps(), 2);
  Vec pa = p, pb = p;
  a.step(pa, to_vec(kGrads[2]));
  b.step(pb, to_vec(kGrads[2]));
  EXPECT_EQ(pa, pb);

  TensorMap bad = saved;
  bad.erase("opt.grad_avg");
  Rmsprop d(3, c);
  try {
    d.load_state(bad, "opt.", "ckpt.safetensors");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt.safetensors"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("opt.grad_avg"), std::string::npos);
  }
  EXPECT_EQ(d.steps(), 0);  // unchanged after a failed load
  bad = saved;
  bad["opt.square_avg"] = Tensor::from_vec(Vec(Vec::Zero(4)));
  EXPECT_THROW(d.load_state(bad, "opt.", "ckpt"), IoError);
}

TEST(OptimTest, ClipGradNormReturnsNormBeforeClipping) {
  Vec g(2);
  g << 3.f, 4.f;
  EXPECT_FLOAT_EQ(clip_grad_norm(g, 1.f), 5.f);
  EXPECT_NEAR(g.norm(), 1.f, 1e-6f);
  EXPECT_NEAR(g(0), 3.f / (5.f + 1e-6f), 1e-7f);
  Vec small(2);
  small << 0.3f, 0.4f;
  EXPECT_FLOAT_EQ(clip_grad_norm(small, 1.f), 0.5f);
  EXPECT_FLOAT_EQ(small(0), 0.3f);  // below the threshold: unchanged
}

TEST(OptimTest, PolyakAndHardCopy) {
  MlpConfig cfg;
  cfg.sizes = {2, 2};
  Rng rng(3);
  Mlp src(cfg, rng), tgt(cfg);
  polyak_update(tgt, src, 0.25f);
  EXPECT_TRUE(tgt.params().isApprox(0.25f * src.params()));
  polyak_update(tgt, src, 0.25f);
  EXPECT_TRUE(tgt.params().isApprox((0.25f * 0.75f + 0.25f) * src.params()));
  hard_copy(tgt, src);
  EXPECT_EQ(tgt.params(), src.params());
  cfg.sizes = {2, 3};
  Mlp other(cfg);
  EXPECT_THROW(polyak_update(other, src, 0.1f), ShapeError);
  EXPECT_THROW(hard_copy(other.params(), src.params()), ShapeError);
}

}  // namespace
}  // namespace gairl
