// Cholesky with jitter escalation: exactness, failure reporting, and no heap use.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "ogpoe/cholesky.hpp"
#include "ogpoe/se_ard_kernel.hpp"

namespace {

using Mat = Eigen::Matrix<double, 6, 6>;

TEST(Cholesky, ReconstructsRandomSpdMatricesOverSeeds) {
  for (unsigned seed = 0; seed < 100; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    Mat B;
    for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = n(rng);
    const Mat A = B * B.transpose() + 0.1 * Mat::Identity();
    Mat L;
    double jitter = -1.0;
    ASSERT_EQ(ogpoe::cholesky_with_jitter(A, L, ogpoe::JitterPolicy{}, jitter), ogpoe::Status::Ok);
    EXPECT_EQ(jitter, 0.0);
    EXPECT_TRUE(L.isLowerTriangular());
    EXPECT_LT((L * L.transpose() - A).cwiseAbs().maxCoeff(), 1e-12 * A.cwiseAbs().maxCoeff());
  }
}

TEST(Cholesky, EscalatesJitterOnSingularKernelMatrix) {
  // Two identical inducing inputs make K_uu exactly singular.
  ogpoe::SeArdKernel<2> k;
  Eigen::Matrix<double, 2, 4> Z;
  Z << 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 1.0, -1.0;
  Eigen::Matrix4d K, L = Eigen::Matrix4d::Zero();
  k.cross(Z, Z, K);
  double jitter = 0.0;
  ASSERT_EQ(ogpoe::cholesky_with_jitter(K, L, ogpoe::JitterPolicy{}, jitter), ogpoe::Status::Ok);
  EXPECT_GT(jitter, 0.0);
  EXPECT_LE(jitter, 1e-4);
  EXPECT_TRUE(L.allFinite());
}

TEST(Cholesky, ReportsIndefiniteAndNonFinite) {
  Mat A = -Mat::Identity();
  Mat L = Mat::Zero();
  double jitter = 0.0;
  EXPECT_EQ(ogpoe::cholesky_with_jitter(A, L, ogpoe::JitterPolicy{}, jitter),
            ogpoe::Status::CholeskyFailed);
  A = Mat::Identity();
  A(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ogpoe::cholesky_with_jitter(A, L, ogpoe::JitterPolicy{}, jitter),
            ogpoe::Status::NonFiniteInput);
  A = Mat::Identity();
  A(3, 1) = A(1, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(ogpoe::cholesky_with_jitter(A, L, ogpoe::JitterPolicy{}, jitter), ogpoe::Status::Ok);
}

TEST(Cholesky, FactorsPaperShapeWithoutHeap) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  static ogpoe::SeArdKernel<21> k;
  static Eigen::Matrix<double, 21, 50> Z = Eigen::Matrix<double, 21, 50>::Random();
  static Eigen::Matrix<double, 50, 50> K, L;
  Eigen::internal::set_is_malloc_allowed(false);
  ogpoe::test::AllocationScope scope;
  k.cross(Z, Z, K);
  double jitter = 0.0;
  const ogpoe::Status s = ogpoe::cholesky_with_jitter(K, L, ogpoe::JitterPolicy{}, jitter);
  const auto allocations = scope.count();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(s, ogpoe::Status::Ok);
  EXPECT_EQ(allocations, 0u);
}

TEST(AllocationCounter, CountsHeapCalls) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  ogpoe::test::AllocationScope scope;
  auto* p = new int(3);
  asm volatile("" : : "r"(p) : "memory");  // keep the compiler from eliding the pair
  delete p;
  void* q = std::malloc(16);
  asm volatile("" : : "r"(q) : "memory");
  std::free(q);
  EXPECT_EQ(scope.count(), 2u);
}

}  // namespace
