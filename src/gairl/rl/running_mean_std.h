// RunningMeanStd: per-feature mean and variance of every observation seen so far (Chan et al.'s
// parallel update, so batches of any size combine exactly), used to normalise the inputs of the
// TRPO policy, its value net and the GAIL discriminator.
#pragma once

#include <cstdint>
#include <utility>

#include "gairl/core/types.h"

namespace gairl {

class RunningMeanStd {
 public:
  RunningMeanStd() = default;
  explicit RunningMeanStd(int dim);

  int dim() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  // Adds the columns of X [dim, batch]. Throws ShapeError stating both row counts.
  void update(const Mat& X);

  const Vec& mean() const { return mean_f_; }
  // √max(var, min_var). The floor (OpenAI baselines uses var ≥ 1e-2) keeps constant features,
  // such as a pole that never moved, from being divided by zero.
  const Vec& std() const { return std_f_; }
  // out = (X − mean) / std, column by column; `out` is resized only when its shape differs.
  void normalize(const Mat& X, Mat& out) const;
  // The (mean, std) pair a saved Policy stores as its obs_normalizer.
  std::pair<Vec, Vec> as_pair() const { return {mean_f_, std_f_}; }
  // The statistics in full precision (what a saved discriminator stores).
  const Eigen::VectorXd& mean64() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }
  // Restores them exactly. ShapeError when the lengths differ.
  void set_moments(const Eigen::VectorXd& mean, const Eigen::VectorXd& var, double count);
  // Restores saved statistics (a policy's obs_mean/obs_std: var = std²). ShapeError when the
  // lengths differ from each other.
  void set(const Vec& mean, const Vec& std, double count);

  static constexpr double kMinVar = 1e-2;

 private:
  Eigen::VectorXd mean_, var_;  // double: sums over millions of steps stay exact enough
  Vec mean_f_, std_f_;          // float copies used by normalize()
  double count_ = 0;
  void refresh();
};

}  // namespace gairl
