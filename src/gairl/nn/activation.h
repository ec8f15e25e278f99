// Elementwise activation functions of the Mlp (identity, tanh, relu), their names as gairl and
// PyTorch spell them, and their forward and backward passes on whole batches.
#pragma once

#include <optional>
#include <string_view>

#include "gairl/core/setting_names.h"
#include "gairl/nn/nn_types.h"

namespace gairl {

enum class Activation {
  kIdentity,  // f(z) = z
  kTanh,      // f(z) = tanh z
  kRelu,      // f(z) = max(z, 0); f'(0) = 0 as in PyTorch
};

// "tanh", "relu", "identity": the names used in configs (a setting: NetConfig::activation) and
// safetensors metadata.
inline SettingNames<Activation> setting_names(Activation) {
  static constexpr SettingName<Activation> names[] = {{Activation::kTanh, "tanh"},
                                                      {Activation::kRelu, "relu"},
                                                      {Activation::kIdentity, "identity"}};
  return names;
}
std::string_view activation_name(Activation a);  // its name above
// "Identity", "Tanh", "ReLU": the torch.nn module that implements it.
std::string_view activation_torch_module(Activation a);
// Inverse of activation_name; nullopt for an unknown name (the caller names the file or key).
std::optional<Activation> parse_activation(std::string_view name);

// y = f(z), elementwise; y may be the same object as z.
template <typename T>
void activate(Activation a, const MatT<T>& z, MatT<T>& y);

// Backward pass: dz = dy ⊙ f'(z). For all three functions f' can be computed from the output
// y = f(z) alone (tanh: 1 - y², relu: [y > 0]), so only outputs need to be kept after a forward
// pass. dz may be the same object as dy.
template <typename T>
void activation_backward(Activation a, const MatT<T>& y, const MatT<T>& dy, MatT<T>& dz);

}  // namespace gairl
