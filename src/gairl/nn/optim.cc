// Adam, RMSprop and SGD updates (PyTorch's formulas), state save/load, clipping, Polyak averaging.
#include "gairl/nn/optim.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"

namespace gairl {

Optimizer::Optimizer(Eigen::Index size, std::vector<std::string> buffer_names) : size_(size) {
  if (size < 0) throw ConfigError(fmt::format("optimiser size must be >= 0 (got {})", size));
  for (auto& n : buffer_names) state_.emplace_back(std::move(n), Vec::Zero(size));
}

const Vec& Optimizer::state(const std::string& name) const {
  for (const auto& [n, v] : state_)
    if (n == name) return v;
  throw ConfigError(fmt::format("{} has no state buffer '{}'", this->name(), name));
}

void Optimizer::check_sizes(const Eigen::Ref<Vec>& params,
                            const Eigen::Ref<const Vec>& grads) const {
  if (params.size() != size_ || grads.size() != size_)
    throw ShapeError(fmt::format("{} built for {} parameters got params of {} and grads of {}",
                                 name(), size_, params.size(), grads.size()));
}

void Optimizer::save_state(TensorMap& out, const std::string& prefix) const {
  out[prefix + "step"] = Tensor::scalar_i64(steps_);
  for (const auto& [n, v] : state_) out[prefix + n] = Tensor::from_vec(v);
}

void Optimizer::load_state(const TensorMap& in, const std::string& prefix,
                           const std::string& source) {
  auto find = [&](const std::string& key) -> const Tensor& {
    auto it = in.find(key);
    if (it == in.end())
      throw IoError(fmt::format("{}: {} state tensor '{}' is missing", source, name(), key));
    return it->second;
  };
  const Tensor& st = find(prefix + "step");
  st.expect(DType::kI64, {}, fmt::format("{}: tensor '{}step'", source, prefix));
  std::vector<Vec> bufs;
  for (const auto& [n, v] : state_) {
    const Tensor& t = find(prefix + n);
    t.expect(DType::kF32, {size_}, fmt::format("{}: tensor '{}{}'", source, prefix, n));
    bufs.push_back(t.to_vec());
  }
  const int64_t step = st.to_i64().front();
  if (step < 0)
    throw IoError(fmt::format("{}: tensor '{}step' is {}, expected >= 0", source, prefix, step));
  // Only now that everything is valid does the state change.
  steps_ = step;
  for (size_t i = 0; i < state_.size(); ++i) state_[i].second = std::move(bufs[i]);
}

// ---- Adam ----

Adam::Adam(Eigen::Index size, AdamConfig config)
    : Optimizer(size, {"exp_avg", "exp_avg_sq"}), config_(config) {}

void Adam::step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) {
  const FlushSubnormals ftz;
  check_sizes(params, grads);
  ++steps_;
  const AdamConfig& c = config_;
  auto m = buffer(0).array();
  auto v = buffer(1).array();
  const double t = static_cast<double>(steps_);
  const float step_size = static_cast<float>(c.lr / (1.0 - std::pow(double(c.beta1), t)));
  const float inv_bc2_sqrt =
      static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(double(c.beta2), t)));
  auto p = params.array();
  if (c.weight_decay != 0.0f) {
    const auto g = grads.array() + c.weight_decay * p;
    m += (1.0f - c.beta1) * (g - m);
    v = c.beta2 * v + (1.0f - c.beta2) * g.square();
  } else {
    const auto g = grads.array();
    m += (1.0f - c.beta1) * (g - m);
    v = c.beta2 * v + (1.0f - c.beta2) * g.square();
  }
  p -= step_size * m / (v.sqrt() * inv_bc2_sqrt + c.eps);
}

// ---- RMSprop ----

Rmsprop::Rmsprop(Eigen::Index size, RmspropConfig config)
    : Optimizer(size,
                [&] {
                  std::vector<std::string> n{"square_avg"};
                  if (config.momentum > 0) n.push_back("momentum_buffer");
                  if (config.centered) n.push_back("grad_avg");
                  return n;
                }()),
      config_(config) {}

void Rmsprop::step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) {
  const FlushSubnormals ftz;
  check_sizes(params, grads);
  ++steps_;
  const RmspropConfig& c = config_;
  const size_t i_mom = 1, i_gavg = c.momentum > 0 ? 2 : 1;
  auto p = params.array();
  // With weight decay the decayed gradient is needed several times: materialise it once.
  Eigen::ArrayXf gd;
  if (c.weight_decay != 0.0f) gd = grads.array() + c.weight_decay * p;
  const Eigen::Ref<const Eigen::ArrayXf> g = c.weight_decay != 0.0f
                                                 ? Eigen::Ref<const Eigen::ArrayXf>(gd)
                                                 : Eigen::Ref<const Eigen::ArrayXf>(grads.array());
  auto s = buffer(0).array();
  s = c.alpha * s + (1.0f - c.alpha) * g.square();
  Eigen::ArrayXf avg;
  if (c.centered) {
    auto ga = buffer(i_gavg).array();
    ga += (1.0f - c.alpha) * (g - ga);
    avg = (s - ga.square()).max(0.0f).sqrt() + c.eps;
  } else {
    avg = s.sqrt() + c.eps;
  }
  if (c.momentum > 0) {
    auto b = buffer(i_mom).array();
    b = c.momentum * b + g / avg;
    p -= c.lr * b;
  } else {
    p -= c.lr * g / avg;
  }
}

// ---- SGD ----

Sgd::Sgd(Eigen::Index size, SgdConfig config)
    : Optimizer(size, config.momentum != 0 ? std::vector<std::string>{"momentum_buffer"}
                                           : std::vector<std::string>{}),
      config_(config) {
  if (config.nesterov && (config.momentum <= 0 || config.dampening != 0))
    throw ConfigError("SGD: Nesterov momentum requires momentum > 0 and dampening 0");
}

void Sgd::step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grads) {
  const FlushSubnormals ftz;
  check_sizes(params, grads);
  const SgdConfig& c = config_;
  auto p = params.array();
  Eigen::ArrayXf g = grads.array();
  if (c.weight_decay != 0.0f) g += c.weight_decay * p;
  if (c.momentum != 0.0f) {
    auto b = buffer(0).array();
    if (steps_ == 0)
      b = g;
    else
      b = c.momentum * b + (1.0f - c.dampening) * g;
    if (c.nesterov)
      g += c.momentum * b;
    else
      g = b;
  }
  p -= c.lr * g;
  ++steps_;
}

// ---- clipping and target networks ----

float clip_grad_norm(Eigen::Ref<Vec> grads, float max_norm) {
  const FlushSubnormals ftz;
  const double norm = grads.cast<double>().norm();
  if (!std::isfinite(norm)) return static_cast<float>(norm);
  const double coef = double(max_norm) / (norm + 1e-6);
  if (coef < 1.0) grads *= static_cast<float>(coef);
  return static_cast<float>(norm);
}

namespace {
void check_pair(const char* fn, Eigen::Index target, Eigen::Index source) {
  if (target != source)
    throw ShapeError(fmt::format("{}: target has {} values, source has {}", fn, target, source));
}
void check_nets(const char* fn, const Mlp& target, const Mlp& source) {
  if (!target.same_shape(source))
    throw ShapeError(
        fmt::format("{}: target is {}, source is {}", fn, target.describe(), source.describe()));
}
}  // namespace

void polyak_update(Eigen::Ref<Vec> target, const Eigen::Ref<const Vec>& source, float tau) {
  check_pair("polyak_update", target.size(), source.size());
  target = (1.0f - tau) * target + tau * source;
}

void polyak_update(Mlp& target, const Mlp& source, float tau) {
  check_nets("polyak_update", target, source);
  polyak_update(target.params(), source.params(), tau);
}

void hard_copy(Eigen::Ref<Vec> target, const Eigen::Ref<const Vec>& source) {
  check_pair("hard_copy", target.size(), source.size());
  target = source;
}

void hard_copy(Mlp& target, const Mlp& source) {
  check_nets("hard_copy", target, source);
  hard_copy(target.params(), source.params());
}

}  // namespace gairl
