// Mlp passes: forward (single and batch), backward (VJP), JVP; float and double instantiations.
#include "gairl/nn/mlp.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "gairl/core/error.h"

namespace gairl {
namespace {

std::string shape_str(Eigen::Index rows, Eigen::Index cols) {
  return fmt::format("{}x{}", rows, cols);
}

// Every column of z ← b. Used instead of the zero fill that Eigen's `z = W·a` would do, followed
// by `z += W·a`, so the bias costs no extra pass over z. (Eigen's b.replicate() is not vectorised
// here and costs ~30× more.)
template <typename T, typename B>
void fill_columns(MatT<T>& z, const B& b) {
  for (Eigen::Index j = 0; j < z.cols(); ++j) z.col(j) = b;
}

// z ← scale·f(z) in place, over the whole contiguous buffer: Eigen vectorises tanh only there;
// column by column (scalar tails) or fused with a broadcast it falls back to scalar std::tanh and
// a layer becomes several times slower.
template <typename Z, typename T>
void activate_inplace(Activation a, T scale, Z& z) {
  auto za = z.array();
  switch (a) {
    case Activation::kIdentity:
      if (scale != T(1)) za *= scale;
      return;
    case Activation::kTanh:
      if (scale == T(1))
        za = za.tanh();
      else
        za = scale * za.tanh();
      return;
    case Activation::kRelu:
      if (scale == T(1))
        za = za.max(T(0));
      else
        za = scale * za.max(T(0));
      return;
  }
}

// d ← d ⊙ f'(z) for y = scale·f(z), with f' computed from y.
template <typename T, typename D>
void times_activation_grad(Activation a, T scale, const MatT<T>& y, D& d) {
  switch (a) {
    case Activation::kIdentity:
      if (scale != T(1)) d *= scale;
      return;
    case Activation::kTanh:
      if (scale == T(1))
        d.array() *= T(1) - y.array().square();
      else  // s·(1 − (y/s)²) = s − y²/s
        d.array() *= scale - y.array().square() * (T(1) / scale);
      return;
    case Activation::kRelu:
      if (scale > T(0))
        d = (y.array() > T(0)).select(d.array() * scale, T(0)).matrix();
      else
        d = (y.array() < T(0)).select(d.array() * scale, T(0)).matrix();
      return;
  }
}

void validate(const MlpConfig& c) {
  if (c.sizes.size() < 2)
    throw ConfigError(fmt::format("Mlp: sizes needs at least an input and an output width (got {})",
                                  c.sizes.size()));
  for (size_t i = 0; i < c.sizes.size(); ++i)
    if (c.sizes[i] < 1)
      throw ConfigError(fmt::format("Mlp: sizes[{}] must be >= 1 (got {})", i, c.sizes[i]));
  if (!std::isfinite(c.output_scale) || c.output_scale == 0.0f)
    throw ConfigError(
        fmt::format("Mlp: output_scale must be finite and non-zero (got {})", c.output_scale));
}

}  // namespace

template <typename T>
BasicMlp<T>::BasicMlp(const MlpConfig& config) : config_(config) {
  validate(config_);
  Eigen::Index off = 0;
  for (size_t l = 0; l + 1 < config_.sizes.size(); ++l) {
    const Eigen::Index in = config_.sizes[l], out = config_.sizes[l + 1];
    w_off_.push_back(off);
    off += in * out;
    b_off_.push_back(off);
    off += out;
  }
  params_ = Vector::Zero(off);
  grads_ = Vector::Zero(off);
}

template <typename T>
BasicMlp<T>::BasicMlp(const MlpConfig& config, Rng& rng) : BasicMlp(config) {
  init(rng);
}

template <typename T>
void BasicMlp<T>::init(Rng& rng) {
  for (int l = 0; l < num_layers(); ++l) init_layer(l, config_.init, config_.init_gain, rng);
}

template <typename T>
void BasicMlp<T>::init_layer(int layer, InitScheme scheme, double gain, Rng& rng) {
  init_linear<T>(scheme, gain, weight(layer), bias(layer), rng);
}

template <typename T>
std::string BasicMlp<T>::describe() const {
  std::string s = fmt::format("Mlp {}", fmt::join(config_.sizes, "-"));
  std::string out(activation_name(config_.output));
  if (config_.output_scale != 1.0f) out = fmt::format("{}*{}", config_.output_scale, out);
  return s + fmt::format(" (hidden {}, output {})", activation_name(config_.hidden), out);
}

template <typename T>
std::string BasicMlp<T>::torch_module() const {
  std::string s = "nn.Sequential(";
  for (int l = 0; l < num_layers(); ++l) {
    const bool last = l + 1 == num_layers();
    s += fmt::format("{}nn.Linear({}, {})", l ? ", " : "", config_.sizes[l], config_.sizes[l + 1]);
    const Activation a = last ? config_.output : config_.hidden;
    if (!last || a != Activation::kIdentity)
      s += fmt::format(", nn.{}()", activation_torch_module(a));
  }
  s += ")";
  if (config_.output_scale != 1.0f) s += fmt::format(" then times {}", config_.output_scale);
  return s;
}

template <typename T>
void BasicMlp<T>::set_params(const Eigen::Ref<const Vector>& p) {
  if (p.size() != params_.size())
    throw ShapeError(fmt::format("{}: set_params got {} values, the network has {} parameters",
                                 describe(), p.size(), params_.size()));
  params_ = p;
}

template <typename T>
typename BasicMlp<T>::WeightMap BasicMlp<T>::weight(int l) {
  return WeightMap(params_.data() + w_off_.at(l), config_.sizes[l + 1], config_.sizes[l]);
}
template <typename T>
typename BasicMlp<T>::ConstWeightMap BasicMlp<T>::weight(int l) const {
  return ConstWeightMap(params_.data() + w_off_.at(l), config_.sizes[l + 1], config_.sizes[l]);
}
template <typename T>
typename BasicMlp<T>::VectorMap BasicMlp<T>::bias(int l) {
  return VectorMap(params_.data() + b_off_.at(l), config_.sizes[l + 1]);
}
template <typename T>
typename BasicMlp<T>::ConstVectorMap BasicMlp<T>::bias(int l) const {
  return ConstVectorMap(params_.data() + b_off_.at(l), config_.sizes[l + 1]);
}
template <typename T>
typename BasicMlp<T>::WeightMap BasicMlp<T>::weight_grad(int l) {
  return WeightMap(grads_.data() + w_off_.at(l), config_.sizes[l + 1], config_.sizes[l]);
}
template <typename T>
typename BasicMlp<T>::VectorMap BasicMlp<T>::bias_grad(int l) {
  return VectorMap(grads_.data() + b_off_.at(l), config_.sizes[l + 1]);
}

template <typename T>
void BasicMlp<T>::check_ready(const char* what) const {
  if (num_layers() == 0)
    throw InvalidState(fmt::format("Mlp::{}: the network is empty (default-constructed)", what));
}

template <typename T>
void BasicMlp<T>::check_cache(const BasicMlpCache<T>& cache, const char* what) const {
  check_ready(what);
  if (cache.act_.size() != static_cast<size_t>(num_layers() + 1) ||
      cache.act_.front().rows() != input_size() || cache.act_.back().rows() != output_size())
    throw InvalidState(fmt::format(
        "{}: {} needs a cache filled by forward_batch of this network first", describe(), what));
}

// ---- forward ----

template <typename T>
const typename BasicMlp<T>::Vector& BasicMlp<T>::forward(const Eigen::Ref<const Vector>& x) const {
  return forward(x, ws_);
}

template <typename T>
const typename BasicMlp<T>::Vector& BasicMlp<T>::forward(const Eigen::Ref<const Vector>& x,
                                                         BasicMlpWorkspace<T>& ws) const {
  check_ready("forward");
  if (x.size() != input_size())
    throw ShapeError(fmt::format("{}: forward input has {} values, expected {}", describe(),
                                 x.size(), input_size()));
  const int L = num_layers();
  if (ws.h_.size() != static_cast<size_t>(L)) ws.h_.resize(L);
  for (int l = 0; l < L; ++l) {
    Vector& h = ws.h_[l];
    h = bias(l);
    if (l == 0)
      h.noalias() += weight(0) * x;
    else
      h.noalias() += weight(l) * ws.h_[l - 1];
    const bool last = l + 1 == L;
    activate_inplace(last ? config_.output : config_.hidden, last ? T(config_.output_scale) : T(1),
                     h);
  }
  return ws.h_.back();
}

template <typename T>
const typename BasicMlp<T>::Matrix& BasicMlp<T>::forward_batch(const Eigen::Ref<const Matrix>& X,
                                                               BasicMlpCache<T>& cache) const {
  check_ready("forward_batch");
  if (X.rows() != input_size())
    throw ShapeError(
        fmt::format("{}: forward_batch input is {}, expected {} rows (one column per "
                    "sample)",
                    describe(), shape_str(X.rows(), X.cols()), input_size()));
  const int L = num_layers();
  const Eigen::Index B = X.cols();
  cache.act_.resize(L + 1);
  cache.act_[0] = X;
  for (int l = 0; l < L; ++l) {
    Matrix& z = cache.act_[l + 1];
    z.resize(config_.sizes[l + 1], B);
    fill_columns(z, bias(l));
    z.noalias() += weight(l) * cache.act_[l];
    const bool last = l + 1 == L;
    activate_inplace(last ? config_.output : config_.hidden, last ? T(config_.output_scale) : T(1),
                     z);
  }
  return cache.act_.back();
}

template <typename T>
typename BasicMlp<T>::Matrix BasicMlp<T>::predict(const Eigen::Ref<const Matrix>& X) const {
  BasicMlpCache<T> cache;
  return forward_batch(X, cache);
}

// ---- backward ----

template <typename T>
void BasicMlp<T>::backward(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                           GradMode mode, Matrix* dX) {
  backward_impl(cache, dY, grads_.data(), mode, dX);
}

template <typename T>
void BasicMlp<T>::backward_into(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                                Eigen::Ref<Vector> grad, GradMode mode, Matrix* dX) const {
  if (grad.size() != num_params())
    throw ShapeError(
        fmt::format("{}: backward_into got a gradient buffer of {} values, the network "
                    "has {} parameters",
                    describe(), grad.size(), num_params()));
  backward_impl(cache, dY, grad.data(), mode, dX);
}

template <typename T>
void BasicMlp<T>::input_gradient(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                                 Matrix& dX) const {
  backward_impl(cache, dY, nullptr, GradMode::kOverwrite, &dX);
}

template <typename T>
void BasicMlp<T>::backward_impl(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                                T* grad, GradMode mode, Matrix* dX) const {
  check_cache(cache, "backward");
  const int L = num_layers();
  const Eigen::Index B = cache.batch_size();
  if (dY.rows() != output_size() || dY.cols() != B)
    throw ShapeError(fmt::format("{}: backward got dY {}, the forward pass gave Y {}", describe(),
                                 shape_str(dY.rows(), dY.cols()), shape_str(output_size(), B)));
  cache.delta_.resize(L);
  const T scale = T(config_.output_scale);
  // The output layer's dL/dz is dY itself for an identity output; no copy then.
  const bool plain_output = config_.output == Activation::kIdentity && scale == T(1);
  if (!plain_output) {
    cache.delta_[L - 1] = dY;
    times_activation_grad(config_.output, scale, cache.act_[L], cache.delta_[L - 1]);
  }
  for (int l = L - 1; l >= 0; --l) {
    const Eigen::Ref<const Matrix> d =
        (l == L - 1 && plain_output) ? dY : Eigen::Ref<const Matrix>(cache.delta_[l]);
    const Matrix& a_in = cache.act_[l];
    if (grad != nullptr) {
      WeightMap gw(grad + w_off_[l], config_.sizes[l + 1], config_.sizes[l]);
      VectorMap gb(grad + b_off_[l], config_.sizes[l + 1]);
      // Into the row-major weight, Eigen computes dWᵀ = a·dᵀ, whose few rows waste its GEMM
      // kernel when `in` is small (an input layer of 4: 2.3× slower); a column-major scratch and
      // a transposing copy of the small result avoids that.
      const bool via_scratch = config_.sizes[l] < config_.sizes[l + 1];
      if (via_scratch) cache.gw_scratch_.noalias() = d * a_in.transpose();
      if (mode == GradMode::kOverwrite) {
        if (via_scratch)
          gw = cache.gw_scratch_;
        else
          gw.noalias() = d * a_in.transpose();
        gb.noalias() = d.rowwise().sum();
      } else {
        if (via_scratch)
          gw += cache.gw_scratch_;
        else
          gw.noalias() += d * a_in.transpose();
        gb.noalias() += d.rowwise().sum();
      }
    }
    if (l > 0) {
      Matrix& prev = cache.delta_[l - 1];
      prev.resize(config_.sizes[l], B);
      prev.noalias() = weight(l).transpose() * d;
      times_activation_grad(config_.hidden, T(1), cache.act_[l], prev);
    } else if (dX != nullptr) {
      dX->resize(input_size(), B);
      dX->noalias() = weight(0).transpose() * d;
    }
  }
}

// ---- JVP ----

template <typename T>
void BasicMlp<T>::jvp(BasicMlpCache<T>& cache, const Eigen::Ref<const Vector>& v,
                      Matrix& Jv) const {
  check_cache(cache, "jvp");
  if (v.size() != num_params())
    throw ShapeError(fmt::format("{}: jvp direction has {} values, the network has {} parameters",
                                 describe(), v.size(), num_params()));
  const int L = num_layers();
  const Eigen::Index B = cache.batch_size();
  for (int l = 0; l < L; ++l) {
    const bool last = l + 1 == L;
    Matrix& t = last ? Jv : cache.tangent_[l % 2];
    ConstWeightMap dw(v.data() + w_off_[l], config_.sizes[l + 1], config_.sizes[l]);
    ConstVectorMap db(v.data() + b_off_[l], config_.sizes[l + 1]);
    t.resize(config_.sizes[l + 1], B);
    // dz = dW·a + W·da + db, where da = 0 for the (fixed) input.
    t.noalias() = dw * cache.act_[l];
    if (l > 0) t.noalias() += weight(l) * cache.tangent_[(l - 1) % 2];
    t.colwise() += db;
    times_activation_grad(last ? config_.output : config_.hidden,
                          last ? T(config_.output_scale) : T(1), cache.act_[l + 1], t);
  }
}

template class BasicMlp<float>;
template class BasicMlp<double>;

}  // namespace gairl
