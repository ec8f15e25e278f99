// Activation names and the batch forward/backward passes (float and double instantiations).
#include "gairl/nn/activation.h"

namespace gairl {

std::string_view activation_name(Activation a) { return setting_name(a); }

std::string_view activation_torch_module(Activation a) {
  switch (a) {
    case Activation::kIdentity:
      return "Identity";
    case Activation::kTanh:
      return "Tanh";
    case Activation::kRelu:
      return "ReLU";
  }
  return "?";
}

std::optional<Activation> parse_activation(std::string_view name) {
  return setting_from_name<Activation>(name);
}

template <typename T>
void activate(Activation a, const MatT<T>& z, MatT<T>& y) {
  switch (a) {
    case Activation::kIdentity:
      if (&y != &z) y = z;
      return;
    case Activation::kTanh:
      y = z.array().tanh().matrix();
      return;
    case Activation::kRelu:
      y = z.array().max(T(0)).matrix();
      return;
  }
}

template <typename T>
void activation_backward(Activation a, const MatT<T>& y, const MatT<T>& dy, MatT<T>& dz) {
  switch (a) {
    case Activation::kIdentity:
      if (&dz != &dy) dz = dy;
      return;
    case Activation::kTanh:
      dz = (dy.array() * (T(1) - y.array().square())).matrix();
      return;
    case Activation::kRelu:
      dz = (y.array() > T(0)).select(dy.array(), T(0)).matrix();
      return;
  }
}

template void activate<float>(Activation, const MatT<float>&, MatT<float>&);
template void activate<double>(Activation, const MatT<double>&, MatT<double>&);
template void activation_backward<float>(Activation, const MatT<float>&, const MatT<float>&,
                                         MatT<float>&);
template void activation_backward<double>(Activation, const MatT<double>&, const MatT<double>&,
                                          MatT<double>&);

}  // namespace gairl
