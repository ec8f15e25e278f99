// Statistics of a handful of seeds: mean, sample standard deviation and the Student-t 95 %
// confidence interval the paper's figures shade, and the alignment of learning curves whose
// evaluation points fall at different env steps in different seeds.
#pragma once

#include <cstdint>
#include <vector>

namespace gairl {

// Mean and confidence interval of n values (one per seed).
struct MeanCi {
  int n = 0;        // values aggregated
  double mean = 0;  // arithmetic mean
  double std = 0;   // sample standard deviation (ddof = 1); 0 when n < 2
  double half = 0;  // CI half-width: t(0.975, n−1)·std/√n; 0 when n < 2
  double lo() const { return mean - half; }
  double hi() const { return mean + half; }
};

// Two-sided `level` (e.g. 0.95) confidence interval of the mean with Student's t.
MeanCi mean_ci(const std::vector<double>& values, double level = 0.95);

// CDF of Student's t with `df` degrees of freedom (df > 0), via the regularized incomplete beta.
double student_t_cdf(double t, double df);
// Quantile: the t with student_t_cdf(t, df) = p, for p in (0, 1).
double student_t_quantile(double p, double df);

// Mean, population variance and count of pooled groups, each given as (mean, population std,
// count): the statistics of all their values together.
struct Pooled {
  double mean = 0;
  double std = 0;  // population standard deviation of the pooled values
  int64_t n = 0;
};
Pooled pool_groups(const std::vector<double>& means, const std::vector<double>& stds,
                   const std::vector<int64_t>& counts);

// One seed's learning curve: x = env steps (increasing), y = mean true return.
struct CurveXY {
  std::vector<double> x, y;
};

// Curves of several seeds on one set of x values with mean and CI per x. When every curve has
// the same x values those are used as they are; otherwise each curve is interpolated linearly on
// `points` evenly spaced x values over the range all curves cover.
struct AlignedCurve {
  std::vector<double> x;
  std::vector<MeanCi> y;
};
AlignedCurve align_curves(const std::vector<CurveXY>& curves, int points = 100,
                          double level = 0.95);

// Linear interpolation of `c` at x (x inside [c.x.front(), c.x.back()]).
double interpolate(const CurveXY& c, double x);

}  // namespace gairl
