// Losses and distribution terms with gradients (float and double instantiations).
#include "gairl/nn/losses.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "gairl/core/error.h"

namespace gairl {
namespace {

template <typename T>
std::string shape_of(const MatT<T>& m) {
  return fmt::format("{}x{}", m.rows(), m.cols());
}

template <typename T>
void check_same(const char* fn, const char* a_name, const MatT<T>& a, const char* b_name,
                const MatT<T>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw ShapeError(
        fmt::format("{}: {} is {} but {} is {}", fn, a_name, shape_of(a), b_name, shape_of(b)));
}

void check_labels(const char* fn, Eigen::Index classes, Eigen::Index batch,
                  std::span<const int> labels) {
  if (static_cast<Eigen::Index>(labels.size()) != batch)
    throw ShapeError(
        fmt::format("{}: {} labels for a batch of {} logit columns", fn, labels.size(), batch));
  for (size_t j = 0; j < labels.size(); ++j)
    if (labels[j] < 0 || labels[j] >= classes)
      throw ShapeError(fmt::format("{}: label of sample {} is {}, expected 0 … {}", fn, j,
                                   labels[j], classes - 1));
}

// Per-sample check of an upstream gradient row against the batch.
template <typename T>
void check_upstream(const char* fn, const RowVecT<T>& d, Eigen::Index batch) {
  if (d.size() != batch)
    throw ShapeError(
        fmt::format("{}: upstream gradient has {} values for a batch of {}", fn, d.size(), batch));
}

// log_std column for sample j (one shared column or one per sample).
template <typename T>
void check_log_std(const char* fn, const MatT<T>& mean, const MatT<T>& log_std) {
  if (log_std.rows() != mean.rows() || (log_std.cols() != 1 && log_std.cols() != mean.cols()))
    throw ShapeError(
        fmt::format("{}: log_std is {} but the mean is {} (log_std needs {} rows and "
                    "1 or {} columns)",
                    fn, shape_of(log_std), shape_of(mean), mean.rows(), mean.cols()));
}

template <typename T>
auto std_col(const MatT<T>& log_std, Eigen::Index j) {
  return log_std.col(log_std.cols() == 1 ? 0 : j);
}

template <typename T>
constexpr T kHalfLog2Pi = T(0.5) * T(1.8378770664093454835606594728112352797);  // ½ log 2π

}  // namespace

template <typename T>
T sigmoid(T x) {
  if (x >= T(0)) return T(1) / (T(1) + std::exp(-x));
  const T e = std::exp(x);
  return e / (T(1) + e);
}

template <typename T>
T mse_loss(const MatT<T>& pred, const MatT<T>& target, MatT<T>* grad) {
  check_same("mse_loss", "pred", pred, "target", target);
  const Eigen::Index n = pred.size();
  if (n == 0) throw ShapeError("mse_loss: empty input");
  if (grad != nullptr) {
    grad->resize(pred.rows(), pred.cols());
    *grad = pred - target;
    const T value = grad->squaredNorm() / T(n);
    *grad *= T(2) / T(n);
    return value;
  }
  return (pred - target).squaredNorm() / T(n);
}

template <typename T>
T huber_loss(const MatT<T>& pred, const MatT<T>& target, MatT<T>* grad, T delta) {
  check_same("huber_loss", "pred", pred, "target", target);
  const Eigen::Index n = pred.size();
  if (n == 0) throw ShapeError("huber_loss: empty input");
  if (!(delta > T(0)))
    throw ShapeError(fmt::format("huber_loss: delta must be > 0 (got {})", delta));
  const auto d = (pred - target).array();
  const auto a = d.abs();
  const T value =
      (a < delta).select(T(0.5) * d.square(), delta * (a - T(0.5) * delta)).sum() / T(n);
  if (grad != nullptr) {
    grad->resize(pred.rows(), pred.cols());
    grad->array() = d.max(-delta).min(delta) / T(n);
  }
  return value;
}

template <typename T>
T bce_with_logits_loss(const MatT<T>& logits, const MatT<T>& targets, MatT<T>* grad) {
  check_same("bce_with_logits_loss", "logits", logits, "targets", targets);
  const Eigen::Index n = logits.size();
  if (n == 0) throw ShapeError("bce_with_logits_loss: empty input");
  const auto x = logits.array();
  const auto y = targets.array();
  const T value = (x.max(T(0)) - x * y + (-x.abs()).exp().log1p()).sum() / T(n);
  if (grad != nullptr) {
    grad->resize(logits.rows(), logits.cols());
    for (Eigen::Index i = 0; i < n; ++i) (*grad)(i) = (sigmoid(logits(i)) - targets(i)) / T(n);
  }
  return value;
}

template <typename T>
void log_softmax(const MatT<T>& logits, MatT<T>& out) {
  out.resize(logits.rows(), logits.cols());
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const T m = logits.col(j).maxCoeff();
    const T lse = m + std::log((logits.col(j).array() - m).exp().sum());
    out.col(j).array() = logits.col(j).array() - lse;
  }
}

template <typename T>
T cross_entropy_loss(const MatT<T>& logits, std::span<const int> labels, MatT<T>* grad) {
  const Eigen::Index B = logits.cols();
  if (B == 0 || logits.rows() == 0) throw ShapeError("cross_entropy_loss: empty input");
  check_labels("cross_entropy_loss", logits.rows(), B, labels);
  MatT<T> lp;
  log_softmax(logits, lp);
  T value = 0;
  for (Eigen::Index j = 0; j < B; ++j) value -= lp(labels[j], j);
  value /= T(B);
  if (grad != nullptr) {
    *grad = lp.array().exp().matrix();
    for (Eigen::Index j = 0; j < B; ++j) (*grad)(labels[j], j) -= T(1);
    *grad /= T(B);
  }
  return value;
}

template <typename T>
void categorical_log_prob(const MatT<T>& logits, std::span<const int> actions, RowVecT<T>& logp) {
  check_labels("categorical_log_prob", logits.rows(), logits.cols(), actions);
  MatT<T> lp;
  log_softmax(logits, lp);
  logp.resize(logits.cols());
  for (Eigen::Index j = 0; j < logits.cols(); ++j) logp(j) = lp(actions[j], j);
}

template <typename T>
void categorical_log_prob_backward(const MatT<T>& logits, std::span<const int> actions,
                                   const RowVecT<T>& dlogp, MatT<T>& dlogits) {
  check_labels("categorical_log_prob_backward", logits.rows(), logits.cols(), actions);
  check_upstream("categorical_log_prob_backward", dlogp, logits.cols());
  MatT<T> lp;
  log_softmax(logits, lp);
  dlogits = -lp.array().exp().matrix();
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    dlogits(actions[j], j) += T(1);
    dlogits.col(j) *= dlogp(j);
  }
}

template <typename T>
void categorical_entropy(const MatT<T>& logits, RowVecT<T>& entropy) {
  MatT<T> lp;
  log_softmax(logits, lp);
  entropy = -(lp.array().exp() * lp.array()).colwise().sum().matrix();
}

template <typename T>
void categorical_entropy_backward(const MatT<T>& logits, const RowVecT<T>& dentropy,
                                  MatT<T>& dlogits) {
  check_upstream("categorical_entropy_backward", dentropy, logits.cols());
  MatT<T> lp;
  log_softmax(logits, lp);
  dlogits.resize(logits.rows(), logits.cols());
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const auto p = lp.col(j).array().exp();
    const T h = -(p * lp.col(j).array()).sum();
    dlogits.col(j).array() = -dentropy(j) * p * (lp.col(j).array() + h);
  }
}

template <typename T>
void categorical_kl(const MatT<T>& old_logits, const MatT<T>& new_logits, RowVecT<T>& kl) {
  check_same("categorical_kl", "old_logits", old_logits, "new_logits", new_logits);
  MatT<T> lo, ln;
  log_softmax(old_logits, lo);
  log_softmax(new_logits, ln);
  kl = (lo.array().exp() * (lo.array() - ln.array())).colwise().sum().matrix();
}

template <typename T>
void categorical_kl_backward(const MatT<T>& old_logits, const MatT<T>& new_logits,
                             const RowVecT<T>& dkl, MatT<T>& dnew_logits) {
  check_same("categorical_kl_backward", "old_logits", old_logits, "new_logits", new_logits);
  check_upstream("categorical_kl_backward", dkl, new_logits.cols());
  MatT<T> lo, ln;
  log_softmax(old_logits, lo);
  log_softmax(new_logits, ln);
  dnew_logits = ((ln.array().exp() - lo.array().exp()).rowwise() * dkl.array()).matrix();
}

template <typename T>
void gaussian_log_prob(const MatT<T>& mean, const MatT<T>& log_std, const MatT<T>& x,
                       RowVecT<T>& logp) {
  check_same("gaussian_log_prob", "x", x, "mean", mean);
  check_log_std("gaussian_log_prob", mean, log_std);
  logp.resize(mean.cols());
  for (Eigen::Index j = 0; j < mean.cols(); ++j) {
    const auto ls = std_col(log_std, j).array();
    const auto z = (x.col(j).array() - mean.col(j).array()) * (-ls).exp();
    logp(j) = (T(-0.5) * z.square() - ls).sum() - T(mean.rows()) * kHalfLog2Pi<T>;
  }
}

template <typename T>
void gaussian_log_prob_backward(const MatT<T>& mean, const MatT<T>& log_std, const MatT<T>& x,
                                const RowVecT<T>& dlogp, MatT<T>* dmean, MatT<T>* dlog_std,
                                MatT<T>* dx) {
  check_same("gaussian_log_prob_backward", "x", x, "mean", mean);
  check_log_std("gaussian_log_prob_backward", mean, log_std);
  check_upstream("gaussian_log_prob_backward", dlogp, mean.cols());
  if (dmean) dmean->resize(mean.rows(), mean.cols());
  if (dx) dx->resize(mean.rows(), mean.cols());
  if (dlog_std) dlog_std->setZero(log_std.rows(), log_std.cols());
  for (Eigen::Index j = 0; j < mean.cols(); ++j) {
    const auto inv_std = (-std_col(log_std, j).array()).exp();
    const VecT<T> z = ((x.col(j).array() - mean.col(j).array()) * inv_std).matrix();
    const VecT<T> g = (dlogp(j) * z.array() * inv_std).matrix();  // dlogp · (x − μ)/σ²
    if (dmean) dmean->col(j) = g;
    if (dx) dx->col(j) = -g;
    if (dlog_std)
      dlog_std->col(log_std.cols() == 1 ? 0 : j).array() += dlogp(j) * (z.array().square() - T(1));
  }
}

template <typename T>
void gaussian_entropy(const MatT<T>& log_std, Eigen::Index batch, RowVecT<T>& entropy) {
  if (log_std.cols() != 1 && log_std.cols() != batch)
    throw ShapeError(
        fmt::format("gaussian_entropy: log_std is {} for a batch of {}", shape_of(log_std), batch));
  entropy.resize(batch);
  const T c = T(log_std.rows()) * (T(0.5) + kHalfLog2Pi<T>);
  for (Eigen::Index j = 0; j < batch; ++j) entropy(j) = std_col(log_std, j).sum() + c;
}

template <typename T>
void gaussian_entropy_backward(const MatT<T>& log_std, const RowVecT<T>& dentropy,
                               MatT<T>& dlog_std) {
  if (log_std.cols() != 1 && log_std.cols() != dentropy.size())
    throw ShapeError(fmt::format("gaussian_entropy_backward: log_std is {} for a batch of {}",
                                 shape_of(log_std), dentropy.size()));
  if (log_std.cols() == 1)
    dlog_std = MatT<T>::Constant(log_std.rows(), 1, dentropy.sum());
  else
    dlog_std = VecT<T>::Ones(log_std.rows()) * dentropy;
}

template <typename T>
void gaussian_kl(const MatT<T>& old_mean, const MatT<T>& old_log_std, const MatT<T>& new_mean,
                 const MatT<T>& new_log_std, RowVecT<T>& kl) {
  check_same("gaussian_kl", "old_mean", old_mean, "new_mean", new_mean);
  check_log_std("gaussian_kl (old)", old_mean, old_log_std);
  check_log_std("gaussian_kl (new)", new_mean, new_log_std);
  kl.resize(new_mean.cols());
  for (Eigen::Index j = 0; j < new_mean.cols(); ++j) {
    const auto lo = std_col(old_log_std, j).array();
    const auto ln = std_col(new_log_std, j).array();
    const auto dm = old_mean.col(j).array() - new_mean.col(j).array();
    kl(j) =
        (ln - lo + ((T(2) * lo).exp() + dm.square()) * T(0.5) * (T(-2) * ln).exp() - T(0.5)).sum();
  }
}

template <typename T>
void gaussian_kl_backward(const MatT<T>& old_mean, const MatT<T>& old_log_std,
                          const MatT<T>& new_mean, const MatT<T>& new_log_std,
                          const RowVecT<T>& dkl, MatT<T>* dnew_mean, MatT<T>* dnew_log_std) {
  check_same("gaussian_kl_backward", "old_mean", old_mean, "new_mean", new_mean);
  check_log_std("gaussian_kl_backward (old)", old_mean, old_log_std);
  check_log_std("gaussian_kl_backward (new)", new_mean, new_log_std);
  check_upstream("gaussian_kl_backward", dkl, new_mean.cols());
  if (dnew_mean) dnew_mean->resize(new_mean.rows(), new_mean.cols());
  if (dnew_log_std) dnew_log_std->setZero(new_log_std.rows(), new_log_std.cols());
  for (Eigen::Index j = 0; j < new_mean.cols(); ++j) {
    const auto lo = std_col(old_log_std, j).array();
    const auto ln = std_col(new_log_std, j).array();
    const auto inv_var = (T(-2) * ln).exp();
    const auto dm = new_mean.col(j).array() - old_mean.col(j).array();
    if (dnew_mean) dnew_mean->col(j).array() = dkl(j) * dm * inv_var;
    if (dnew_log_std)
      dnew_log_std->col(new_log_std.cols() == 1 ? 0 : j).array() +=
          dkl(j) * (T(1) - ((T(2) * lo).exp() + dm.square()) * inv_var);
  }
}

#define GAIRL_INSTANTIATE_LOSSES(T)                                                                \
  template T sigmoid<T>(T);                                                                        \
  template T mse_loss<T>(const MatT<T>&, const MatT<T>&, MatT<T>*);                                \
  template T huber_loss<T>(const MatT<T>&, const MatT<T>&, MatT<T>*, T);                           \
  template T bce_with_logits_loss<T>(const MatT<T>&, const MatT<T>&, MatT<T>*);                    \
  template void log_softmax<T>(const MatT<T>&, MatT<T>&);                                          \
  template T cross_entropy_loss<T>(const MatT<T>&, std::span<const int>, MatT<T>*);                \
  template void categorical_log_prob<T>(const MatT<T>&, std::span<const int>, RowVecT<T>&);        \
  template void categorical_log_prob_backward<T>(const MatT<T>&, std::span<const int>,             \
                                                 const RowVecT<T>&, MatT<T>&);                     \
  template void categorical_entropy<T>(const MatT<T>&, RowVecT<T>&);                               \
  template void categorical_entropy_backward<T>(const MatT<T>&, const RowVecT<T>&, MatT<T>&);      \
  template void categorical_kl<T>(const MatT<T>&, const MatT<T>&, RowVecT<T>&);                    \
  template void categorical_kl_backward<T>(const MatT<T>&, const MatT<T>&, const RowVecT<T>&,      \
                                           MatT<T>&);                                              \
  template void gaussian_log_prob<T>(const MatT<T>&, const MatT<T>&, const MatT<T>&, RowVecT<T>&); \
  template void gaussian_log_prob_backward<T>(const MatT<T>&, const MatT<T>&, const MatT<T>&,      \
                                              const RowVecT<T>&, MatT<T>*, MatT<T>*, MatT<T>*);    \
  template void gaussian_entropy<T>(const MatT<T>&, Eigen::Index, RowVecT<T>&);                    \
  template void gaussian_entropy_backward<T>(const MatT<T>&, const RowVecT<T>&, MatT<T>&);         \
  template void gaussian_kl<T>(const MatT<T>&, const MatT<T>&, const MatT<T>&, const MatT<T>&,     \
                               RowVecT<T>&);                                                       \
  template void gaussian_kl_backward<T>(const MatT<T>&, const MatT<T>&, const MatT<T>&,            \
                                        const MatT<T>&, const RowVecT<T>&, MatT<T>*, MatT<T>*);

GAIRL_INSTANTIATE_LOSSES(float)
GAIRL_INSTANTIATE_LOSSES(double)

}  // namespace gairl
