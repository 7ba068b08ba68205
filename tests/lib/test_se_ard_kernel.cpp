// SE-ARD kernel values and adjoints against finite differences, over many random seeds.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>

#include "ogpoe/se_ard_kernel.hpp"

namespace {

constexpr int D = 3;
constexpr int NA = 5;
constexpr int NB = 4;
using Kernel = ogpoe::SeArdKernel<D>;
using MatA = Eigen::Matrix<double, D, NA>;
using MatB = Eigen::Matrix<double, D, NB>;
using MatK = Eigen::Matrix<double, NA, NB>;

// The adjoints' packing buffers (ogpoe/dense/level3.hpp), for every extent here (up to 10).
ogpoe::dense::PackBuffers pack() {
  static ogpoe::dense::PackStorage<ogpoe::dense::lhs_pack(D, 10), ogpoe::dense::rhs_pack(10, 10)> p;
  return p.buffers();
}

Kernel random_kernel(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Kernel k;
  k.log_sf2 = u(rng);
  for (int d = 0; d < D; ++d) k.log_ell(d) = 0.5 * u(rng);
  return k;
}

template <class M>
M random_matrix(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  M m;
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = n(rng);
  return m;
}

// L = sum(G .* K(A, B)): its gradient is exactly what cross_adjoint computes.
double scalar_loss(const Kernel& k, const MatA& A, const MatB& B, const MatK& G) {
  MatK K;
  k.cross(A, B, K);
  return G.cwiseProduct(K).sum();
}

TEST(SeArdKernel, MatchesDefinition) {
  Kernel k;
  k.log_sf2 = std::log(2.0);
  k.log_ell << std::log(0.5), std::log(1.0), std::log(2.0);
  Eigen::Vector3d a(0.1, -0.2, 0.3), b(0.4, 0.0, -1.0);
  const double r2 = std::pow(0.3 / 0.5, 2) + std::pow(0.2 / 1.0, 2) + std::pow(1.3 / 2.0, 2);
  EXPECT_NEAR(k(a, b), 2.0 * std::exp(-0.5 * r2), 1e-15);
  Eigen::Matrix<double, 3, 1> A = a;
  Eigen::Matrix<double, 3, 1> B = b;
  Eigen::Matrix<double, 1, 1> K;
  k.cross(A, B, K);
  EXPECT_NEAR(K(0, 0), k(a, b), 1e-15);
  EXPECT_DOUBLE_EQ(k(a, a), 2.0);
}

TEST(SeArdKernel, AdjointMatchesCentralDifferencesOverSeeds) {
  for (unsigned seed = 0; seed < 50; ++seed) {
    std::mt19937 rng(seed);
    Kernel k = random_kernel(rng);
    const MatA A = random_matrix<MatA>(rng);
    const MatB B = random_matrix<MatB>(rng);
    const MatK G = random_matrix<MatK>(rng);
    MatK K;
    k.cross(A, B, K);
    double g_sf2 = 0.0;
    Kernel::Vector g_ell = Kernel::Vector::Zero();
    MatA gA = MatA::Zero();
    MatB gB = MatB::Zero();
    Eigen::MatrixBase<MatA>* pA = &gA;
    Eigen::MatrixBase<MatB>* pB = &gB;
    EXPECT_TRUE(k.cross_adjoint(A, B, K, G, g_sf2, g_ell, pA, pB, pack()));

    const double h = 1e-6;
    auto check = [&](double analytic, double plus, double minus, const char* what) {
      const double fd = (plus - minus) / (2.0 * h);
      EXPECT_NEAR(analytic, fd, 1e-6 * (1.0 + std::fabs(fd))) << what << " seed " << seed;
    };
    {
      Kernel kp = k, km = k;
      kp.log_sf2 += h;
      km.log_sf2 -= h;
      check(g_sf2, scalar_loss(kp, A, B, G), scalar_loss(km, A, B, G), "log_sf2");
    }
    for (int d = 0; d < D; ++d) {
      Kernel kp = k, km = k;
      kp.log_ell(d) += h;
      km.log_ell(d) -= h;
      check(g_ell(d), scalar_loss(kp, A, B, G), scalar_loss(km, A, B, G), "log_ell");
    }
    for (Eigen::Index i = 0; i < A.size(); ++i) {
      MatA Ap = A, Am = A;
      Ap(i) += h;
      Am(i) -= h;
      check(gA(i), scalar_loss(k, Ap, B, G), scalar_loss(k, Am, B, G), "A");
    }
    for (Eigen::Index i = 0; i < B.size(); ++i) {
      MatB Bp = B, Bm = B;
      Bp(i) += h;
      Bm(i) -= h;
      check(gB(i), scalar_loss(k, A, Bp, G), scalar_loss(k, A, Bm, G), "B");
    }
  }
}

// Each of the partial paths (only grad_A, only grad_B, neither) gives the same numbers as the full
// adjoint: they share K2's cross term through one product instead of two.
TEST(SeArdKernel, PartialAdjointsEqualTheFullAdjoint) {
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    const Kernel k = random_kernel(rng);
    const MatA A = random_matrix<MatA>(rng);
    const MatB B = random_matrix<MatB>(rng);
    const MatK G = random_matrix<MatK>(rng);
    MatK K;
    k.cross(A, B, K);
    double sf_full = 0.0;
    Kernel::Vector ell_full = Kernel::Vector::Zero();
    MatA gA_full = MatA::Zero();
    MatB gB_full = MatB::Zero();
    Eigen::MatrixBase<MatA>* pA = &gA_full;
    Eigen::MatrixBase<MatB>* pB = &gB_full;
    EXPECT_TRUE(k.cross_adjoint(A, B, K, G, sf_full, ell_full, pA, pB, pack()));
    for (int mode = 0; mode < 3; ++mode) {
      double sf = 0.0;
      Kernel::Vector ell = Kernel::Vector::Zero();
      MatA gA = MatA::Zero();
      MatB gB = MatB::Zero();
      Eigen::MatrixBase<MatA>* qA = mode == 0 ? &gA : nullptr;
      Eigen::MatrixBase<MatB>* qB = mode == 1 ? &gB : nullptr;
      EXPECT_TRUE(k.cross_adjoint(A, B, K, G, sf, ell, qA, qB, pack()));
      EXPECT_NEAR(sf, sf_full, 1e-13) << "mode " << mode;
      EXPECT_LT((ell - ell_full).cwiseAbs().maxCoeff(), 1e-12) << "mode " << mode;
      if (mode == 0) {
        EXPECT_LT((gA - gA_full).cwiseAbs().maxCoeff(), 1e-12);
      }
      if (mode == 1) {
        EXPECT_LT((gB - gB_full).cwiseAbs().maxCoeff(), 1e-12);
      }
    }
  }
}

// self_adjoint(A, K(A, A), G) = cross_adjoint(A, A, ...) with both input gradients summed, for a
// non-symmetric G; and against central differences of L = sum(G .* K(A, A)).
TEST(SeArdKernel, SelfAdjointEqualsTheSumOfBothArgumentsAndFiniteDifferences) {
  using MatAA = Eigen::Matrix<double, NA, NA>;
  for (unsigned seed = 0; seed < 30; ++seed) {
    std::mt19937 rng(seed);
    const Kernel k = random_kernel(rng);
    const MatA A = random_matrix<MatA>(rng);
    const MatAA G = random_matrix<MatAA>(rng);
    MatAA K;
    k.cross(A, A, K);
    double sf_ref = 0.0, sf = 0.0;
    Kernel::Vector ell_ref = Kernel::Vector::Zero(), ell = Kernel::Vector::Zero();
    MatA g_ref = MatA::Zero(), g = MatA::Zero();
    Eigen::MatrixBase<MatA>* p_ref = &g_ref;
    EXPECT_TRUE(k.cross_adjoint(A, A, K, G, sf_ref, ell_ref, p_ref, p_ref, pack()));
    Eigen::MatrixBase<MatA>* p = &g;
    EXPECT_TRUE(k.self_adjoint(A, K, G, sf, ell, p, pack()));
    EXPECT_NEAR(sf, sf_ref, 1e-12);
    EXPECT_LT((ell - ell_ref).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((g - g_ref).cwiseAbs().maxCoeff(), 1e-11);
    const double h = 1e-6;
    auto loss = [&](const Kernel& kk, const MatA& AA) {
      MatAA KK;
      kk.cross(AA, AA, KK);
      return G.cwiseProduct(KK).sum();
    };
    for (Eigen::Index i = 0; i < A.size(); ++i) {
      MatA Ap = A, Am = A;
      Ap(i) += h;
      Am(i) -= h;
      const double fd = (loss(k, Ap) - loss(k, Am)) / (2.0 * h);
      EXPECT_NEAR(g(i), fd, 1e-6 * (1.0 + std::fabs(fd))) << "seed " << seed;
    }
    for (int d = 0; d < D; ++d) {
      Kernel kp = k, km = k;
      kp.log_ell(d) += h;
      km.log_ell(d) -= h;
      const double fd = (loss(kp, A) - loss(km, A)) / (2.0 * h);
      EXPECT_NEAR(ell(d), fd, 1e-6 * (1.0 + std::fabs(fd))) << "seed " << seed;
    }
  }
}

// Blocks of fixed-size storage (the first n columns of a batch) give the same adjoint as the
// fixed-size matrices of that size.
TEST(SeArdKernel, AdjointOnBlocksOfLargerStorageEqualsFixedSize) {
  std::mt19937 rng(7);
  const Kernel k = random_kernel(rng);
  const MatA A = random_matrix<MatA>(rng);
  Eigen::Matrix<double, D, 10> Bstore = random_matrix<Eigen::Matrix<double, D, 10>>(rng);
  Eigen::Matrix<double, NA, 10> Kstore, Gstore = random_matrix<Eigen::Matrix<double, NA, 10>>(rng);
  const MatB B = Bstore.leftCols(NB);
  const MatK G = Gstore.leftCols(NB);
  MatK K = MatK::Zero();
  Kstore.setZero();
  k.cross(A, B, K);
  k.cross(A, Bstore.leftCols(NB), Kstore.leftCols(NB));
  // A block may take the exp's scalar tail where the fixed-size matrix takes a packet: rounding.
  EXPECT_LT((K - Kstore.leftCols(NB)).cwiseAbs().maxCoeff(), 4e-16 * K.cwiseAbs().maxCoeff());
  double sf1 = 0.0, sf2 = 0.0;
  Kernel::Vector e1 = Kernel::Vector::Zero(), e2 = Kernel::Vector::Zero();
  MatA g1 = MatA::Zero(), g2 = MatA::Zero();
  Eigen::MatrixBase<MatA>* p1 = &g1;
  Eigen::MatrixBase<MatA>* p2 = &g2;
  Eigen::MatrixBase<MatB>* none = nullptr;
  EXPECT_TRUE(k.cross_adjoint(A, B, K, G, sf1, e1, p1, none, pack()));
  EXPECT_TRUE(k.cross_adjoint(
      A, Bstore.leftCols(NB), Kstore.leftCols(NB), Gstore.leftCols(NB), sf2, e2, p2,
      static_cast<Eigen::MatrixBase<Eigen::Matrix<double, D, 10>>*>(nullptr), pack()));
  EXPECT_NEAR(sf1, sf2, 1e-13);
  EXPECT_LT((e1 - e2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((g1 - g2).cwiseAbs().maxCoeff(), 1e-12);
}

// Far-apart points: the kernel value is floored at exp(kKernelLogFloor), a normal number, never a
// subnormal (whose arithmetic costs x86 a microcode assist per operation: a data-dependent
// slowdown, docs/wcet.md) and never zero; near points are unaffected.
TEST(SeArdKernel, FarPointsGiveTheFlooredValueNeverASubnormal) {
  Kernel k;
  k.log_sf2 = std::log(3.0);
  k.log_ell.setConstant(std::log(0.1));
  MatA A = MatA::Zero();
  MatB B;
  for (int j = 0; j < NB; ++j) B.col(j).setConstant(10.0 + 10.0 * j);  // r^2 from 3e4 to 4.8e5
  MatK K;
  k.cross(A, B, K);
  const double floor_value = std::exp(ogpoe::kKernelLogFloor);
  for (Eigen::Index i = 0; i < K.size(); ++i) {
    EXPECT_EQ(std::fpclassify(K(i)), FP_NORMAL) << K(i);
    EXPECT_GE(K(i), std::numeric_limits<double>::min());
    EXPECT_NEAR(K(i), floor_value, 1e-15 * floor_value);
  }
  EXPECT_EQ(std::fpclassify(k(A.col(0), B.col(NB - 1))), FP_NORMAL);
  // Within the floor's reach the definition holds exactly as before.
  B.setConstant(0.05);
  k.cross(A, B, K);
  EXPECT_NEAR(K(0, 0), 3.0 * std::exp(-0.5 * D * 0.25), 1e-15);
}

}  // namespace
