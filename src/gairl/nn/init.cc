// Linear-layer initialisers (PyTorch definitions; our own draws from gairl::Rng).
#include "gairl/nn/init.h"

#include <Eigen/QR>
#include <cmath>

namespace gairl {

const char* init_scheme_name(InitScheme s) {
  switch (s) {
    case InitScheme::kTorchDefault:
      return "torch_default";
    case InitScheme::kXavierUniform:
      return "xavier_uniform";
    case InitScheme::kOrthogonal:
      return "orthogonal";
  }
  return "?";
}

double activation_gain(Activation a) {
  switch (a) {
    case Activation::kIdentity:
      return 1.0;
    case Activation::kTanh:
      return 5.0 / 3.0;
    case Activation::kRelu:
      return std::sqrt(2.0);
  }
  return 1.0;
}

template <typename T>
void init_linear(InitScheme scheme, double gain, Eigen::Map<RowMajorMatT<T>> weight,
                 Eigen::Map<VecT<T>> bias, Rng& rng) {
  const Eigen::Index out = weight.rows(), in = weight.cols();
  switch (scheme) {
    case InitScheme::kTorchDefault: {
      // kaiming_uniform_(a=√5) reduces to bound 1/√fan_in; the bias uses the same bound.
      const double bound = in > 0 ? 1.0 / std::sqrt(static_cast<double>(in)) : 0.0;
      for (Eigen::Index i = 0; i < out; ++i)
        for (Eigen::Index j = 0; j < in; ++j) weight(i, j) = T(rng.uniform(-bound, bound));
      for (Eigen::Index i = 0; i < out; ++i) bias(i) = T(rng.uniform(-bound, bound));
      return;
    }
    case InitScheme::kXavierUniform: {
      const double bound = gain * std::sqrt(6.0 / static_cast<double>(in + out));
      for (Eigen::Index i = 0; i < out; ++i)
        for (Eigen::Index j = 0; j < in; ++j) weight(i, j) = T(rng.uniform(-bound, bound));
      bias.setZero();
      return;
    }
    case InitScheme::kOrthogonal: {
      // Decompose the taller orientation so that Q has orthonormal columns, as torch does.
      const bool transpose = out < in;
      const Eigen::Index m = transpose ? in : out, n = transpose ? out : in;
      Eigen::MatrixXd a(m, n);
      for (Eigen::Index i = 0; i < out; ++i)
        for (Eigen::Index j = 0; j < in; ++j) {
          const double z = rng.normal();
          if (transpose)
            a(j, i) = z;
          else
            a(i, j) = z;
        }
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
      Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(m, n);
      for (Eigen::Index k = 0; k < n; ++k)
        if (qr.matrixQR()(k, k) < 0) q.col(k) = -q.col(k);
      q *= gain;
      if (transpose)
        weight = q.transpose().cast<T>();
      else
        weight = q.cast<T>();
      bias.setZero();
      return;
    }
  }
}

template void init_linear<float>(InitScheme, double, Eigen::Map<RowMajorMatT<float>>,
                                 Eigen::Map<VecT<float>>, Rng&);
template void init_linear<double>(InitScheme, double, Eigen::Map<RowMajorMatT<double>>,
                                  Eigen::Map<VecT<double>>, Rng&);

}  // namespace gairl
