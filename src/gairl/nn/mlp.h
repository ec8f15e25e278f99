// The multilayer perceptron every learner uses: forward passes (one input, allocation-free; or a
// batch), the vector–Jacobian product (gradients w.r.t. parameters and input) and the forward-mode
// Jacobian–vector product w.r.t. the parameters, over one contiguous parameter buffer.
//
// Layout. All parameters live in one flat buffer, layer by layer: W0 (row-major [out, in], the
// memory order of PyTorch's nn.Linear.weight), b0, W1, b1, … . params() and grads() are views of
// that buffer and of a gradient buffer of the same layout, so conjugate gradient, Polyak averaging,
// target-network copies, clipping by global norm and the optimisers work on flat vectors for free,
// and the flat vector equals torch.nn.utils.parameters_to_vector of the matching nn.Sequential.
//
// Batches are column-major: one column per sample (X is [input_size, batch]).
//
// Threading. All const methods that take a cache or a workspace are safe to call concurrently on
// the same network as long as each thread uses its own cache/workspace (and its own gradient
// buffer for backward_into). forward(x) without a workspace uses one inside the object: it is
// const so that const owners can evaluate the network, but two threads must not call it on the
// same object at once. Changing parameters while another thread evaluates is a data race.
#pragma once

#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/nn/activation.h"
#include "gairl/nn/init.h"
#include "gairl/nn/nn_types.h"

namespace gairl {

struct MlpConfig {
  std::vector<int> sizes;  // widths from input to output, e.g. {4, 100, 100, 2}: 3 linear layers
  Activation hidden = Activation::kTanh;      // after every linear layer but the last (paper: tanh)
  Activation output = Activation::kIdentity;  // after the last linear layer
  float output_scale = 1.0f;  // y = output_scale · output(z): with kTanh and N, the human reward
                              // net's N·tanh output (paper, Sec. 4); must be finite and non-zero
  InitScheme init = InitScheme::kTorchDefault;  // how the Rng constructor draws parameters
  float init_gain = 1.0f;  // gain of Xavier / orthogonal init (activation_gain() gives torch's)
};

// Whether backward writes or adds to the gradient buffer (adding lets several forward passes,
// e.g. the expert and the generator batch of the discriminator, contribute to one update).
enum class GradMode { kOverwrite, kAccumulate };

template <typename T>
class BasicMlp;

// The state one batch forward pass leaves for backward() and jvp(): a copy of the input and every
// layer's output, plus scratch space. Keep one cache per pass that is in flight; buffers are
// reused, so after the first pass at a given batch size no call allocates.
template <typename T>
class BasicMlpCache {
 public:
  bool empty() const { return act_.empty(); }
  const MatT<T>& input() const { return act_.front(); }  // [input_size, batch]
  const MatT<T>& output() const { return act_.back(); }  // [output_size, batch]
  Eigen::Index batch_size() const { return empty() ? 0 : act_.front().cols(); }

 private:
  friend class BasicMlp<T>;
  std::vector<MatT<T>> act_;    // act_[0] = X; act_[l + 1] = output of linear layer l (activated)
  std::vector<MatT<T>> delta_;  // backward: dL/dz of layer l
  MatT<T> tangent_[2];          // jvp: tangents of consecutive layers, ping-ponged
  MatT<T> gw_scratch_;          // backward: column-major weight gradient of a narrow-input layer
};

// Scratch for the single-input forward pass (one vector per layer).
template <typename T>
class BasicMlpWorkspace {
 private:
  friend class BasicMlp<T>;
  std::vector<VecT<T>> h_;
};

template <typename T>
class BasicMlp {
 public:
  using Matrix = MatT<T>;
  using Vector = VecT<T>;
  using WeightMap = Eigen::Map<RowMajorMatT<T>>;
  using ConstWeightMap = Eigen::Map<const RowMajorMatT<T>>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  // An empty network (no layers): a placeholder to assign to; every pass throws InvalidState.
  BasicMlp() = default;
  // All parameters zero. Throws ConfigError for fewer than two sizes, a size < 1 or a bad scale.
  explicit BasicMlp(const MlpConfig& config);
  // Parameters drawn with config.init and config.init_gain, layer by layer.
  BasicMlp(const MlpConfig& config, Rng& rng);

  // Redraws all parameters with the configured scheme.
  void init(Rng& rng);
  // Redraws linear layer `layer` (0-based) with another scheme, e.g. orthogonal with gain 0.01
  // for a policy's output layer.
  void init_layer(int layer, InitScheme scheme, double gain, Rng& rng);

  const MlpConfig& config() const { return config_; }
  const std::vector<int>& sizes() const { return config_.sizes; }
  int num_layers() const { return static_cast<int>(w_off_.size()); }  // linear layers
  int input_size() const { return config_.sizes.empty() ? 0 : config_.sizes.front(); }
  int output_size() const { return config_.sizes.empty() ? 0 : config_.sizes.back(); }
  Eigen::Index num_params() const { return params_.size(); }
  // "Mlp 4-100-100-2 (hidden tanh, output identity)"; the scale shows as "output 3*tanh".
  std::string describe() const;
  // The equivalent PyTorch module, e.g. "nn.Sequential(nn.Linear(4, 100), nn.Tanh(), …)".
  std::string torch_module() const;
  // Same sizes (activations may differ): what copying parameters needs.
  bool same_shape(const BasicMlp& other) const { return sizes() == other.sizes(); }

  // ---- parameters and gradients: flat views (see the layout above) ----
  VectorMap params() { return VectorMap(params_.data(), params_.size()); }
  ConstVectorMap params() const { return ConstVectorMap(params_.data(), params_.size()); }
  VectorMap grads() { return VectorMap(grads_.data(), grads_.size()); }
  ConstVectorMap grads() const { return ConstVectorMap(grads_.data(), grads_.size()); }
  // Throws ShapeError stating both sizes when p has the wrong length.
  void set_params(const Eigen::Ref<const Vector>& p);
  void zero_grad() { grads_.setZero(); }

  // Views of linear layer `layer`: weight [out, in] and bias [out], in params() / grads().
  WeightMap weight(int layer);
  ConstWeightMap weight(int layer) const;
  VectorMap bias(int layer);
  ConstVectorMap bias(int layer) const;
  WeightMap weight_grad(int layer);
  VectorMap bias_grad(int layer);
  // Offsets of a layer's weight and bias in the flat buffer (for slicing a flat direction).
  Eigen::Index weight_offset(int layer) const { return w_off_.at(layer); }
  Eigen::Index bias_offset(int layer) const { return b_off_.at(layer); }

  // ---- forward ----
  // One input x [input_size] → output [output_size]. No allocation after the first call. The
  // returned reference points into the workspace and is valid until its next use.
  const Vector& forward(const Eigen::Ref<const Vector>& x) const;  // object's own workspace
  const Vector& forward(const Eigen::Ref<const Vector>& x, BasicMlpWorkspace<T>& ws) const;
  // A batch X [input_size, batch] → Y [output_size, batch] = cache.output(). The cache keeps what
  // backward() and jvp() need.
  const Matrix& forward_batch(const Eigen::Ref<const Matrix>& X, BasicMlpCache<T>& cache) const;
  // Convenience for code off the hot path: allocates a cache on every call.
  Matrix predict(const Eigen::Ref<const Matrix>& X) const;

  // ---- backward (vector–Jacobian product) ----
  // Given dY = dL/dY [output_size, batch] for the pass held in `cache`, sets or adds dL/dθ to
  // grads(), summed over the batch columns (a mean loss's 1/batch is already in dY, as the loss
  // functions' gradients have it). If dX is non-null it receives dL/dX [input_size, batch] (TD3's
  // actor update reads dQ/da from the action rows of the critic's input gradient). The cache's
  // forward state is not changed, only its scratch space, so backward may be called repeatedly.
  void backward(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                GradMode mode = GradMode::kOverwrite, Matrix* dX = nullptr);
  // The same into a caller-owned flat gradient buffer of num_params() values.
  void backward_into(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                     Eigen::Ref<Vector> grad, GradMode mode, Matrix* dX = nullptr) const;
  // Only dL/dX; parameter gradients are neither computed nor touched.
  void input_gradient(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY,
                      Matrix& dX) const;

  // ---- forward-mode Jacobian–vector product w.r.t. the parameters ----
  // Jv [output_size, batch] = (∂Y/∂θ)·v at the parameters and input of the pass in `cache`, for a
  // flat direction v of num_params() values laid out like params(). With backward() this gives
  // TRPO's Fisher-vector product Jᵀ·M·J·v without materialising J.
  void jvp(BasicMlpCache<T>& cache, const Eigen::Ref<const Vector>& v, Matrix& Jv) const;

  // The same network in another precision (tests run gradient checks in double).
  template <typename U>
  BasicMlp<U> cast() const {
    BasicMlp<U> out(config_);
    out.set_params(params_.template cast<U>());
    return out;
  }

 private:
  void check_ready(const char* what) const;
  void check_cache(const BasicMlpCache<T>& cache, const char* what) const;
  void backward_impl(BasicMlpCache<T>& cache, const Eigen::Ref<const Matrix>& dY, T* grad,
                     GradMode mode, Matrix* dX) const;

  MlpConfig config_;
  Vector params_;
  Vector grads_;
  std::vector<Eigen::Index> w_off_, b_off_;  // per linear layer
  mutable BasicMlpWorkspace<T> ws_;          // for forward(x) without a workspace
};

using Mlp = BasicMlp<float>;
using MlpCache = BasicMlpCache<float>;
using MlpWorkspace = BasicMlpWorkspace<float>;
using MlpD = BasicMlp<double>;  // for gradient checks
using MlpCacheD = BasicMlpCache<double>;

}  // namespace gairl
