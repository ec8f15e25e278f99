// The build's numbers do not depend on the machine it runs on: Eigen blocks its matrix products
// for fixed cache sizes (CMakeLists.txt: EIGEN_NO_CPUID and EIGEN_DEFAULT_L*_CACHE_SIZE), not for
// the sizes this CPU reports, and the block sizes do change a product's last bits.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>

#include "gairl/core/rng.h"
#include "gairl/nn/nn_types.h"

namespace gairl {
namespace {

TEST(PortableNumbers, EigenUsesFixedCacheSizesNotTheCpus) {
#if defined(__x86_64__)
  EXPECT_EQ(Eigen::l1CacheSize(), 32 * 1024);
  EXPECT_EQ(Eigen::l2CacheSize(), 1024 * 1024);
  EXPECT_EQ(Eigen::l3CacheSize(), 32 * 1024 * 1024);
#else
  GTEST_SKIP() << "cache sizes are fixed on x86-64 only";
#endif
}

// Why they must be fixed: the same product under the cache sizes of two common cores (32 and
// 48 KiB of L1) sums its k = 1024 terms in other blocks and rounds differently (AVX2 kernels).
TEST(PortableNumbers, CacheSizesChangeTheBitsOfALongProduct) {
#if !GAIRL_FIXED_CODEGEN
  GTEST_SKIP() << "measured for the portable build's AVX2 kernels (-march=native may differ)";
#endif
  Rng rng(7);
  MatT<float> a(100, 1024), b(1024, 100);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = static_cast<float>(rng.normal());
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = static_cast<float>(rng.normal());
  const std::ptrdiff_t l1 = Eigen::l1CacheSize(), l2 = Eigen::l2CacheSize(),
                       l3 = Eigen::l3CacheSize();
  Eigen::setCpuCacheSizes(32 * 1024, l2, l3);
  const MatT<float> small_l1 = a * b;
  Eigen::setCpuCacheSizes(48 * 1024, l2, l3);
  const MatT<float> large_l1 = a * b;
  Eigen::setCpuCacheSizes(l1, l2, l3);
  EXPECT_NE(std::memcmp(small_l1.data(), large_l1.data(), sizeof(float) * small_l1.size()), 0);
  EXPECT_LT((small_l1 - large_l1).cwiseAbs().maxCoeff(), 1e-3f);
}

}  // namespace
}  // namespace gairl
