// Optimisers with PyTorch's update rules (so published hyperparameters transfer), working on flat
// parameter/gradient buffers such as Mlp::params()/grads(); gradient clipping by global norm;
// Polyak averaging and hard copies for target networks.
//
// Each optimiser is built for one buffer size; its state (step count and moment vectors) can be
// read and saved as named tensors for checkpoints (save_state/load_state). Copying an optimiser
// copies its state.
#pragma once

#if defined(__SSE__)
#include <xmmintrin.h>
#endif
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gairl/core/types.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/tensor.h"

namespace gairl {

class Optimizer {
 public:
  virtual ~Optimizer() = default;

  // One update: params ← params − (rule)(grads). Both must have size() values (ShapeError
  // stating both sizes otherwise).
  virtual void step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) = 0;
  void step(Mlp& net) { step(net.params(), net.grads()); }

  virtual float lr() const = 0;
  virtual void set_lr(float lr) = 0;     // e.g. for a learning-rate schedule
  virtual const char* name() const = 0;  // "Adam", "RMSprop", "SGD"

  Eigen::Index size() const { return size_; }
  int64_t steps() const { return steps_; }  // updates done (torch's state["step"])

  // State buffers by name, e.g. Adam's "exp_avg" and "exp_avg_sq" (torch's names), each size().
  const std::vector<std::pair<std::string, Vec>>& state() const { return state_; }
  const Vec& state(const std::string& name) const;  // throws ConfigError for an unknown name

  // Adds prefix+"step" (I64 scalar) and prefix+<buffer name> (F32 [size]) to `out`.
  void save_state(TensorMap& out, const std::string& prefix) const;
  // Restores what save_state wrote; `source` (a file name) appears in the IoError raised for a
  // missing tensor or a wrong dtype/shape.
  void load_state(const TensorMap& in, const std::string& prefix, const std::string& source);

 protected:
  Optimizer(Eigen::Index size, std::vector<std::string> buffer_names);
  void check_sizes(const Eigen::Ref<Vec>& params, const Eigen::Ref<const Vec>& grads) const;
  Vec& buffer(size_t i) { return state_[i].second; }

  int64_t steps_ = 0;

 private:
  Eigen::Index size_;
  std::vector<std::pair<std::string, Vec>> state_;
};

struct AdamConfig {
  float lr = 1e-3f;           // step size (torch.optim.Adam default)
  float beta1 = 0.9f;         // decay of the first-moment average
  float beta2 = 0.999f;       // decay of the second-moment average
  float eps = 1e-8f;          // added after the square root of the bias-corrected second moment
  float weight_decay = 0.0f;  // L2 term wd·θ added to the gradient (torch's, not AdamW's); off
};

// Subnormal floats make x86 SIMD arithmetic on them about a hundred times slower, and optimiser
// state is full of them: the second moment of a gradient that is almost always zero decays by β₂
// every step into the subnormal range. While one of these is alive, subnormal inputs and results
// count as zero (SSE FTZ + DAZ; the previous mode comes back at its end; a no-op elsewhere). The
// optimiser steps and clip_grad_norm use one, and so does the off-policy loop's training phase.
// Measured with perf, the rl-baselines3-zoo CartPole DQN workload spent 45 % of its time in
// Adam::step and 10 % in clip_grad_norm; with FTZ there and over the whole training phase it ran
// in 17.6 s instead of 26.7 s, with the same final numbers. A flushed value is below 1.2e-38.
class FlushSubnormals {
 public:
#if defined(__SSE__)
  FlushSubnormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }
  ~FlushSubnormals() { _mm_setcsr(saved_); }
  FlushSubnormals(const FlushSubnormals&) = delete;
  FlushSubnormals& operator=(const FlushSubnormals&) = delete;

 private:
  unsigned saved_;
#endif
};

// torch.optim.Adam's defaults with step size `lr` (the learners' settings give lr as a double).
inline AdamConfig adam_with_lr(double lr) {
  AdamConfig a;
  a.lr = static_cast<float>(lr);
  return a;
}

// Adam (Kingma & Ba 2015) as torch.optim.Adam (amsgrad off):
//   t ← t+1; g ← g + wd·θ; m ← β1·m + (1−β1)·g; v ← β2·v + (1−β2)·g²
//   θ ← θ − lr/(1−β1ᵗ) · m / (√v / √(1−β2ᵗ) + eps)
class Adam : public Optimizer {
 public:
  explicit Adam(Eigen::Index size, AdamConfig config = {});
  using Optimizer::step;
  void step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) override;
  float lr() const override { return config_.lr; }
  void set_lr(float lr) override { config_.lr = lr; }
  const char* name() const override { return "Adam"; }
  const AdamConfig& config() const { return config_; }

 private:
  AdamConfig config_;
};

struct RmspropConfig {
  float lr = 1e-2f;           // step size (torch.optim.RMSprop default)
  float alpha = 0.99f;        // decay of the squared-gradient average
  float eps = 1e-8f;          // added after the square root
  float weight_decay = 0.0f;  // L2 term added to the gradient; off
  float momentum = 0.0f;      // momentum of the scaled step; 0 = none
  bool centered = false;      // divide by the gradient's estimated standard deviation instead
};

// RMSprop as torch.optim.RMSprop:
//   g ← g + wd·θ; s ← α·s + (1−α)·g²
//   centred: ḡ ← α·ḡ + (1−α)·g; d = √(s − ḡ²) + eps, else d = √s + eps
//   momentum > 0: b ← μ·b + g/d; θ ← θ − lr·b   else θ ← θ − lr·g/d
// (s − ḡ² is clamped at 0 against rounding, where torch would produce NaN.)
class Rmsprop : public Optimizer {
 public:
  explicit Rmsprop(Eigen::Index size, RmspropConfig config = {});
  using Optimizer::step;
  void step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) override;
  float lr() const override { return config_.lr; }
  void set_lr(float lr) override { config_.lr = lr; }
  const char* name() const override { return "RMSprop"; }
  const RmspropConfig& config() const { return config_; }

 private:
  RmspropConfig config_;
};

struct SgdConfig {
  float lr = 1e-3f;        // step size (torch.optim.SGD default)
  float momentum = 0.0f;   // heavy-ball momentum; 0 = plain SGD
  float dampening = 0.0f;  // scales the gradient added to the momentum buffer by (1 − dampening)
  float weight_decay = 0.0f;  // L2 term added to the gradient; off
  bool nesterov = false;      // Nesterov momentum (needs momentum > 0 and dampening 0)
};

// SGD as torch.optim.SGD:
//   g ← g + wd·θ; first step b ← g, later b ← μ·b + (1−dampening)·g
//   g ← nesterov ? g + μ·b : b (when μ > 0); θ ← θ − lr·g
class Sgd : public Optimizer {
 public:
  explicit Sgd(Eigen::Index size, SgdConfig config = {});
  using Optimizer::step;
  void step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) override;
  float lr() const override { return config_.lr; }
  void set_lr(float lr) override { config_.lr = lr; }
  const char* name() const override { return "SGD"; }
  const SgdConfig& config() const { return config_; }

 private:
  SgdConfig config_;
};

// torch.nn.utils.clip_grad_norm_ for one flat buffer: returns the global L2 norm before clipping
// and, when it exceeds max_norm, scales grads by max_norm / (norm + 1e-6). A non-finite norm is
// returned with the gradients left as they are, so the caller can skip the step.
float clip_grad_norm(Eigen::Ref<Vec> grads, float max_norm);

// Polyak averaging of target networks: target ← (1 − tau)·target + tau·source (tau = 0.005 in
// TD3). ShapeError stating both sizes on mismatch.
void polyak_update(Eigen::Ref<Vec> target, const Eigen::Ref<const Vec>& source, float tau);
void polyak_update(Mlp& target, const Mlp& source, float tau);
// target ← source (DQN's periodic target-network update).
void hard_copy(Eigen::Ref<Vec> target, const Eigen::Ref<const Vec>& source);
void hard_copy(Mlp& target, const Mlp& source);

}  // namespace gairl
