// RunningMeanStd: batched mean/variance update and normalisation.
#include "gairl/rl/running_mean_std.h"

#include <fmt/format.h>

#include "gairl/core/error.h"

namespace gairl {

RunningMeanStd::RunningMeanStd(int dim)
    : mean_(Eigen::VectorXd::Zero(dim)), var_(Eigen::VectorXd::Ones(dim)) {
  refresh();
}

void RunningMeanStd::update(const Mat& X) {
  if (X.rows() != mean_.size())
    throw ShapeError(fmt::format("RunningMeanStd: batch has {} rows, the statistics have {}",
                                 X.rows(), mean_.size()));
  const double n = static_cast<double>(X.cols());
  if (n == 0) return;
  const Eigen::MatrixXd Xd = X.cast<double>();
  const Eigen::VectorXd bmean = Xd.rowwise().mean();
  const Eigen::VectorXd bvar = (Xd.colwise() - bmean).array().square().rowwise().sum() / n;
  if (count_ == 0) {
    mean_ = bmean;
    var_ = bvar;
    count_ = n;
  } else {
    // Chan, Golub & LeVeque's pairwise combination of two (count, mean, M2) summaries.
    const double total = count_ + n;
    const Eigen::VectorXd delta = bmean - mean_;
    mean_ += delta * (n / total);
    var_ =
        (var_ * count_ + bvar * n + delta.array().square().matrix() * (count_ * n / total)) / total;
    count_ = total;
  }
  refresh();
}

void RunningMeanStd::set(const Vec& mean, const Vec& std, double count) {
  if (mean.size() != std.size())
    throw ShapeError(
        fmt::format("RunningMeanStd: mean has {} values, std has {}", mean.size(), std.size()));
  mean_ = mean.cast<double>();
  var_ = std.cast<double>().array().square().matrix();
  count_ = count;
  refresh();
}

void RunningMeanStd::set_moments(const Eigen::VectorXd& mean, const Eigen::VectorXd& var,
                                 double count) {
  if (mean.size() != var.size())
    throw ShapeError(
        fmt::format("RunningMeanStd: mean has {} values, var has {}", mean.size(), var.size()));
  mean_ = mean;
  var_ = var;
  count_ = count;
  refresh();
}

void RunningMeanStd::refresh() {
  mean_f_ = mean_.cast<float>();
  std_f_ = var_.array().max(kMinVar).sqrt().matrix().cast<float>();
}

void RunningMeanStd::normalize(const Mat& X, Mat& out) const {
  if (X.rows() != mean_f_.size())
    throw ShapeError(fmt::format("RunningMeanStd: input has {} rows, the statistics have {}",
                                 X.rows(), mean_f_.size()));
  if (out.rows() != X.rows() || out.cols() != X.cols()) out.resize(X.rows(), X.cols());
  out = (X.colwise() - mean_f_).array().colwise() / std_f_.array();
}

}  // namespace gairl
