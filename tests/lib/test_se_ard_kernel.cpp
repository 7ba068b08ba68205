// SE-ARD kernel values and adjoints against finite differences, over many random seeds.
#include <gtest/gtest.h>

#include <Eigen/Core>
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
    k.cross_adjoint(A, B, K, G, g_sf2, g_ell, pA, pB);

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

}  // namespace
