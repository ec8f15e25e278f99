// Student-t confidence intervals and curve alignment for the report (experiment/stats.h).
#include "gairl/experiment/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gairl/core/error.h"

namespace gairl {

namespace {

// Continued fraction of the regularized incomplete beta I_x(a, b), evaluated with the modified
// Lentz method; converges fast for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-15;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double f = d;
  for (int m = 1; m <= 500; ++m) {
    // Even step: d_{2m} = m (b − m) x / ((a + 2m − 1)(a + 2m)).
    double num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    d = 1 + num * d;
    c = 1 + num / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    f *= c * d;
    // Odd step: d_{2m+1} = −(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
    d = 1 + num * d;
    c = 1 + num / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = c * d;
    f *= delta;
    if (std::abs(delta - 1) < kEps) break;
  }
  return f;
}

double regularized_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(log_front) * beta_continued_fraction(a, b, x) / a;
  return 1 - std::exp(log_front) * beta_continued_fraction(b, a, 1 - x) / b;
}

}  // namespace

double student_t_cdf(double t, double df) {
  if (!(df > 0)) throw Error("student_t_cdf: degrees of freedom must be > 0");
  if (std::isinf(t)) return t > 0 ? 1 : 0;
  // Near 0, df/(df + t²) rounds to 1; there the complementary form keeps full precision.
  if (t * t < df) {
    const double half = 0.5 * regularized_beta(0.5, df / 2, t * t / (df + t * t));
    return t > 0 ? 0.5 + half : 0.5 - half;
  }
  const double tail = 0.5 * regularized_beta(df / 2, 0.5, df / (df + t * t));
  return t > 0 ? 1 - tail : tail;
}

double student_t_quantile(double p, double df) {
  if (!(p > 0 && p < 1)) throw Error("student_t_quantile: p must be in (0, 1)");
  // The CDF is increasing: bisection on a bracket wide enough for df ≥ 1 down to p = 1e-12.
  double lo = -1e7, hi = 1e7;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, std::abs(lo)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MeanCi mean_ci(const std::vector<double>& v, double level) {
  MeanCi r;
  r.n = static_cast<int>(v.size());
  if (v.empty()) {
    r.mean = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double sum = 0;
  for (double x : v) sum += x;
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double ss = 0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(ss / (r.n - 1));
  r.half = student_t_quantile(0.5 + level / 2, r.n - 1) * r.std / std::sqrt(double(r.n));
  return r;
}

Pooled pool_groups(const std::vector<double>& means, const std::vector<double>& stds,
                   const std::vector<int64_t>& counts) {
  Pooled p;
  double sum = 0, sum_sq = 0;
  for (size_t i = 0; i < means.size(); ++i) {
    const double n = static_cast<double>(counts[i]);
    p.n += counts[i];
    sum += n * means[i];
    sum_sq += n * (stds[i] * stds[i] + means[i] * means[i]);
  }
  if (p.n == 0) return p;
  p.mean = sum / p.n;
  p.std = std::sqrt(std::max(0.0, sum_sq / p.n - p.mean * p.mean));
  return p;
}

double interpolate(const CurveXY& c, double x) {
  if (c.x.size() == 1) return c.y[0];
  auto it = std::lower_bound(c.x.begin(), c.x.end(), x);
  if (it == c.x.begin()) return c.y.front();
  if (it == c.x.end()) return c.y.back();
  const size_t j = static_cast<size_t>(it - c.x.begin());
  const double x0 = c.x[j - 1], x1 = c.x[j];
  if (x1 == x0) return c.y[j];
  const double w = (x - x0) / (x1 - x0);
  return (1 - w) * c.y[j - 1] + w * c.y[j];
}

AlignedCurve align_curves(const std::vector<CurveXY>& curves, int points, double level) {
  AlignedCurve out;
  std::vector<const CurveXY*> cs;
  for (const CurveXY& c : curves)
    if (!c.x.empty()) cs.push_back(&c);
  if (cs.empty()) return out;
  bool same = true;
  for (const CurveXY* c : cs) same = same && c->x == cs[0]->x;
  if (same) {
    out.x = cs[0]->x;
  } else {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    for (const CurveXY* c : cs) {
      lo = std::max(lo, c->x.front());
      hi = std::min(hi, c->x.back());
    }
    if (hi < lo) return out;  // no x that every seed covers
    const int n = hi > lo ? std::max(2, points) : 1;
    for (int i = 0; i < n; ++i) out.x.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
  }
  for (size_t i = 0; i < out.x.size(); ++i) {
    std::vector<double> ys;
    for (const CurveXY* c : cs) ys.push_back(same ? c->y[i] : interpolate(*c, out.x[i]));
    out.y.push_back(mean_ci(ys, level));
  }
  return out;
}

}  // namespace gairl
