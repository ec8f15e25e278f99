// Loss functions and distribution terms with their gradients, PyTorch's definitions and mean
// reductions. Batches are column-major (one column per sample), as for Mlp. Templates on the
// scalar: use them with Mat / RowVec (float); the tests also instantiate double.
//
// Two shapes of API:
//  - Scalar losses (mse, huber, bce, cross-entropy) return the mean loss and, if `grad` is
//    non-null, write dL/dinput into it (same shape as the input, the 1/N of the mean included),
//    ready to hand to Mlp::backward.
//  - Per-sample distribution terms (log-probabilities, entropies, KL) write one value per sample
//    into a row vector; a matching *_backward takes the upstream gradient per sample (e.g. the
//    TRPO surrogate's ratio·advantage/batch) and returns gradients w.r.t. the inputs.
// Output matrices are resized as needed; no allocation when they already have the right shape.
#pragma once

#include <span>

#include "gairl/nn/nn_types.h"

namespace gairl {

// ---- regression and classification losses (mean over all elements / samples) ----

// mean((pred − target)²), torch.nn.MSELoss(). Throws ShapeError stating both shapes on mismatch.
template <typename T>
T mse_loss(const MatT<T>& pred, const MatT<T>& target, MatT<T>* grad = nullptr);

// Huber loss with threshold delta, torch.nn.HuberLoss(delta): 0.5·d² if |d| < delta, else
// delta·(|d| − 0.5·delta), averaged. delta = 1 is torch.nn.SmoothL1Loss() (DQN's loss).
template <typename T>
T huber_loss(const MatT<T>& pred, const MatT<T>& target, MatT<T>* grad = nullptr, T delta = T(1));

// Binary cross-entropy on logits, torch.nn.BCEWithLogitsLoss(): mean of
// max(x, 0) − x·y + log(1 + e^{−|x|}), stable for any |x|. Targets y in [0, 1].
// grad = (σ(x) − y) / N.
template <typename T>
T bce_with_logits_loss(const MatT<T>& logits, const MatT<T>& targets, MatT<T>* grad = nullptr);

// Logistic sigmoid σ(x) = 1/(1 + e^{−x}), evaluated without overflow.
template <typename T>
T sigmoid(T x);

// ---- categorical distributions (logits [classes, batch]) ----

// Column-wise log-softmax: out(i, j) = x(i, j) − log Σ_k exp x(k, j), stable (max subtracted).
template <typename T>
void log_softmax(const MatT<T>& logits, MatT<T>& out);

// Mean cross-entropy of integer labels (0 … classes−1), torch.nn.CrossEntropyLoss().
// grad = (softmax − onehot) / batch. A wrong label count, or a label outside 0 … classes−1, is a
// ShapeError naming the sample (also for the categorical_log_prob functions).
template <typename T>
T cross_entropy_loss(const MatT<T>& logits, std::span<const int> labels, MatT<T>* grad = nullptr);

// logp(j) = log softmax(logits(:, j))[actions[j]]: a categorical policy's log-probability.
template <typename T>
void categorical_log_prob(const MatT<T>& logits, std::span<const int> actions, RowVecT<T>& logp);
// dlogits(:, j) = dlogp(j)·(onehot(actions[j]) − softmax(:, j)).
template <typename T>
void categorical_log_prob_backward(const MatT<T>& logits, std::span<const int> actions,
                                   const RowVecT<T>& dlogp, MatT<T>& dlogits);

// H(j) = −Σ_i p_i log p_i of softmax(logits(:, j)).
template <typename T>
void categorical_entropy(const MatT<T>& logits, RowVecT<T>& entropy);
// dlogits(i, j) = −dH(j)·p_i·(log p_i + H(j)).
template <typename T>
void categorical_entropy_backward(const MatT<T>& logits, const RowVecT<T>& dentropy,
                                  MatT<T>& dlogits);

// KL(old ‖ new)(j) = Σ_i p_old,i (log p_old,i − log p_new,i), the TRPO constraint.
template <typename T>
void categorical_kl(const MatT<T>& old_logits, const MatT<T>& new_logits, RowVecT<T>& kl);
// Gradient w.r.t. the new logits: dkl(j)·(p_new − p_old); the old distribution is a constant.
template <typename T>
void categorical_kl_backward(const MatT<T>& old_logits, const MatT<T>& new_logits,
                             const RowVecT<T>& dkl, MatT<T>& dnew_logits);

// ---- diagonal Gaussian distributions ----
// mean and x are [dims, batch]; log_std is [dims, batch] (one std per sample, e.g. a network
// output) or [dims, 1] (state-independent, shared by the batch, as TRPO/PPO policies usually
// learn it). Gradients w.r.t. log_std have log_std's shape (summed over the batch for one column).

// logp(j) = Σ_d −½((x − μ)/σ)² − log σ − ½ log 2π.
template <typename T>
void gaussian_log_prob(const MatT<T>& mean, const MatT<T>& log_std, const MatT<T>& x,
                       RowVecT<T>& logp);
// dmean = dlogp·(x − μ)/σ², dlog_std = dlogp·(((x − μ)/σ)² − 1); dx (optional) = −dmean.
// Any of the output pointers may be null.
template <typename T>
void gaussian_log_prob_backward(const MatT<T>& mean, const MatT<T>& log_std, const MatT<T>& x,
                                const RowVecT<T>& dlogp, MatT<T>* dmean, MatT<T>* dlog_std,
                                MatT<T>* dx = nullptr);

// H = Σ_d log σ + ½(1 + log 2π), per sample; `batch` gives the number of samples when log_std has
// one column (otherwise it must equal log_std's columns).
template <typename T>
void gaussian_entropy(const MatT<T>& log_std, Eigen::Index batch, RowVecT<T>& entropy);
// dlog_std = dH (broadcast over dims; summed over the batch for a one-column log_std).
template <typename T>
void gaussian_entropy_backward(const MatT<T>& log_std, const RowVecT<T>& dentropy,
                               MatT<T>& dlog_std);

// KL(old ‖ new)(j) = Σ_d log(σ_new/σ_old) + (σ_old² + (μ_old − μ_new)²)/(2σ_new²) − ½.
template <typename T>
void gaussian_kl(const MatT<T>& old_mean, const MatT<T>& old_log_std, const MatT<T>& new_mean,
                 const MatT<T>& new_log_std, RowVecT<T>& kl);
// Gradients w.r.t. the new distribution (the old one is a constant):
// dnew_mean = dkl·(μ_new − μ_old)/σ_new²,
// dnew_log_std = dkl·(1 − (σ_old² + (μ_old − μ_new)²)/σ_new²).
template <typename T>
void gaussian_kl_backward(const MatT<T>& old_mean, const MatT<T>& old_log_std,
                          const MatT<T>& new_mean, const MatT<T>& new_log_std,
                          const RowVecT<T>& dkl, MatT<T>* dnew_mean, MatT<T>* dnew_log_std);

}  // namespace gairl
