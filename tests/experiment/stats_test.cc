// Student-t quantiles, confidence intervals, pooling and curve alignment (experiment/stats.h).
#include "gairl/experiment/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gairl {
namespace {

TEST(StudentT, QuantilesMatchTables) {
  // t(0.975, df) from standard tables.
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062047, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.30265273, 1e-7);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.77644511, 1e-7);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.22813885, 1e-7);
  EXPECT_NEAR(student_t_quantile(0.975, 1e6), 1.95996, 1e-4);  // → normal
  EXPECT_NEAR(student_t_quantile(0.5, 3), 0.0, 1e-9);
  EXPECT_NEAR(student_t_quantile(0.025, 2), -4.30265273, 1e-7);
}

TEST(StudentT, CdfIsSymmetricAndMonotone) {
  for (double df : {1.0, 2.5, 9.0}) {
    EXPECT_NEAR(student_t_cdf(0, df), 0.5, 1e-12);
    EXPECT_NEAR(student_t_cdf(1.3, df) + student_t_cdf(-1.3, df), 1.0, 1e-12);
    EXPECT_LT(student_t_cdf(0.5, df), student_t_cdf(0.6, df));
  }
  // Cauchy (df = 1): F(t) = 1/2 + atan(t)/π.
  EXPECT_NEAR(student_t_cdf(2.0, 1), 0.5 + std::atan(2.0) / M_PI, 1e-12);
}

TEST(MeanCi, ThreeSeeds) {
  const MeanCi m = mean_ci({400, 450, 500});
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(m.mean, 450);
  EXPECT_NEAR(m.std, 50, 1e-12);
  EXPECT_NEAR(m.half, 4.30265273 * 50 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(m.lo(), 450 - m.half, 1e-12);
}

TEST(MeanCi, OneValueHasNoInterval) {
  const MeanCi m = mean_ci({7});
  EXPECT_EQ(m.n, 1);
  EXPECT_EQ(m.mean, 7);
  EXPECT_EQ(m.half, 0);
  EXPECT_TRUE(std::isnan(mean_ci({}).mean));
}

TEST(PoolGroups, EqualsStatisticsOfAllValues) {
  // Groups {1, 3} and {4, 6, 8}: all values 1, 3, 4, 6, 8 → mean 4.4, population var 5.84.
  const Pooled p = pool_groups({2, 6}, {1, std::sqrt(8.0 / 3)}, {2, 3});
  EXPECT_EQ(p.n, 5);
  EXPECT_NEAR(p.mean, 4.4, 1e-12);
  EXPECT_NEAR(p.std * p.std, 5.84, 1e-12);
}

TEST(AlignCurves, SameStepsAreKept) {
  const AlignedCurve a = align_curves({{{1000, 2000}, {100, 200}}, {{1000, 2000}, {300, 400}}});
  ASSERT_EQ(a.x.size(), 2u);
  EXPECT_EQ(a.x[1], 2000);
  EXPECT_DOUBLE_EQ(a.y[0].mean, 200);
  EXPECT_DOUBLE_EQ(a.y[1].mean, 300);
  EXPECT_NEAR(a.y[1].half, 12.7062047 * std::sqrt(2.0 * 100 * 100) / std::sqrt(2.0), 1e-4);
}

TEST(AlignCurves, DifferentStepsAreInterpolatedOnTheCommonRange) {
  // y = x/10 sampled at different steps in each seed, and y = x/10 + 10.
  const AlignedCurve a =
      align_curves({{{0, 100, 200, 300}, {0, 10, 20, 30}}, {{50, 250}, {15, 35}}}, 5);
  ASSERT_EQ(a.x.size(), 5u);
  EXPECT_DOUBLE_EQ(a.x.front(), 50);
  EXPECT_DOUBLE_EQ(a.x.back(), 250);
  for (size_t i = 0; i < a.x.size(); ++i) EXPECT_NEAR(a.y[i].mean, a.x[i] / 10 + 5, 1e-9);
  EXPECT_TRUE(align_curves({{{0, 1}, {0, 0}}, {{2, 3}, {0, 0}}}).x.empty());  // no overlap
}

}  // namespace
}  // namespace gairl
