// Parameter initialisers of a linear layer with PyTorch's definitions (torch.nn.Linear's default,
// torch.nn.init.xavier_uniform_, torch.nn.init.orthogonal_), drawn from a gairl::Rng.
#pragma once

#include <Eigen/Core>

#include "gairl/core/rng.h"
#include "gairl/nn/activation.h"
#include "gairl/nn/nn_types.h"

namespace gairl {

enum class InitScheme {
  // nn.Linear.reset_parameters(): W and b ~ U(-1/√fan_in, 1/√fan_in); the gain is ignored.
  kTorchDefault,
  // xavier_uniform_(W, gain): W ~ U(±gain·√(6 / (fan_in + fan_out))); b = 0.
  kXavierUniform,
  // orthogonal_(W, gain): W = gain · Q of the QR decomposition of a standard-normal matrix,
  // the signs of Q's columns fixed by diag(R) (rows or columns orthonormal, whichever are
  // fewer); b = 0.
  kOrthogonal,
};

// "torch_default", "xavier_uniform", "orthogonal".
const char* init_scheme_name(InitScheme s);

// torch.nn.init.calculate_gain: identity 1, tanh 5/3, relu √2.
double activation_gain(Activation a);

// Fills one linear layer's weight [out, in] (row-major, PyTorch's memory order) and bias [out].
// Numbers are drawn in double precision in row-major order, weights first, so a float and a double
// layer initialised from equal Rng states agree up to rounding.
template <typename T>
void init_linear(InitScheme scheme, double gain, Eigen::Map<RowMajorMatT<T>> weight,
                 Eigen::Map<VecT<T>> bias, Rng& rng);

}  // namespace gairl
