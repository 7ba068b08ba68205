// The online free energy F(b) (docs/math.md B1-B5) against the exact marginal likelihood of the
// model it approximates, for inducing inputs b that differ from the old ones a.
//
// The old posterior enters as a Gaussian pseudo-likelihood of the old inducing values,
// t(a) = q_old(a) / p(a) = exp(C_a - 1/2 a' P_a a + a' H_a), on a = f(Z_a). The approximate model
// after the new batch is p(f) t(f(Z_a)) p(y | f), and its evidence
//   Z_approx = int N([f_a; f_X]; 0, K) exp(C_a - 1/2 f_a' P_a f_a + f_a' H_a) N(y; f_X, sn2 I)
// is a Gaussian integral over [f(Z_a); f(X)] computed here with dense matrices (long double).
// With theta fixed, F(b) is a variational lower bound on log Z_approx for EVERY b (the jitter is
// an auxiliary noise on u_b = f(Z) + e, which leaves the marginal model of f unchanged), and it
// reaches log Z_approx when the Nystrom approximation through b is exact.
// Measured (2026-12-18): at every factorisable K_bb + eps sf2 I with cond < 1e10 (always so at the
// production jitter eps = 1e-6) F <= log Z_approx, the largest F - log Z_approx being -1.4e-5; F
// exceeds it only at zero jitter with duplicated inducing inputs (cond(K_bb) > 1e18: round-off).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/2x20x1x200.hpp"
#include "ogpoe/shapes/3x20x1x200.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"
#include "online_evidence_reference.hpp"

namespace {

using ogpoe::GpHyperparameters;
using ogpoe::OnlineBound;

// log Z_approx of p(f) t(f(Z_a)) p(y | f) for one output, R = 1. With Lambda = blockdiag(P_a,
// I / sn2) and eta = [H_a; y / sn2]:
//   log Z = C_a - n/2 log(2 pi sn2) - |y|^2 / (2 sn2) - 1/2 log|I + S K S|
//           + 1/2 eta' (K^-1 + Lambda)^-1 eta,   S = Lambda^(1/2),
// (K^-1 + Lambda)^-1 = K - K S (I + S K S)^-1 S K, so K need not be invertible. The kernel matrix
// is built here; the dense long-double algebra is compiled once (online_evidence_reference.cpp).
template <int D, int M>
long double exact_log_evidence(const GpHyperparameters<D>& h, const Eigen::Matrix<double, D, M>& Za,
                               const Eigen::Matrix<double, M, M>& Pa,
                               const Eigen::Matrix<double, M, 1>& Ha, double Ca,
                               const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  const Eigen::Index n = X.cols(), N = M + n;
  Eigen::MatrixXd pts(D, N);
  pts << Za, X;
  Eigen::MatrixXd K(N, N);
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < N; ++j)
      K(i, j) = h.kernel(Eigen::Matrix<double, D, 1>(pts.col(i)),
                         Eigen::Matrix<double, D, 1>(pts.col(j)));
  bool factorised = false;
  const long double logZ = ogpoe::test::exact_online_log_evidence(
      K, Eigen::MatrixXd(Pa), Eigen::VectorXd(Ha), Ca, y, h.noise_variance(), factorised);
  EXPECT_TRUE(factorised) << "I + S K S is not positive definite";
  return logZ;
}

enum class Draw { Uniform, NearOld, NearData, Mixed, NearDuplicates, Collapsed };

const char* name(Draw d) {
  switch (d) {
    case Draw::Uniform:
      return "uniform";
    case Draw::NearOld:
      return "near-old";
    case Draw::NearData:
      return "near-data";
    case Draw::Mixed:
      return "mixed";
    case Draw::NearDuplicates:
      return "near-duplicates";
    case Draw::Collapsed:
      return "collapsed";
  }
  return "?";
}

// A random set of new inducing inputs b of the kind an optimiser may visit: anywhere, near the
// old ones, near the batch, a mix, with near-duplicates (ill-conditioned K_bb) or collapsed onto
// a few points (K_bb numerically singular but for the jitter).
template <int D, int M>
Eigen::Matrix<double, D, M> draw_b(Draw kind, std::mt19937& rng,
                                   const Eigen::Matrix<double, D, M>& Za, const Eigen::MatrixXd& X,
                                   double ell) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_int_distribution<int> pick_a(0, M - 1);
  std::uniform_int_distribution<int> pick_x(0, static_cast<int>(X.cols()) - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix<double, D, M> b;
  for (int j = 0; j < M; ++j) {
    Eigen::Matrix<double, D, 1> z;
    for (int d = 0; d < D; ++d) z(d) = nd(rng);
    switch (kind) {
      case Draw::Uniform:
        b.col(j) = 2.5 * z;
        break;
      case Draw::NearOld:
        b.col(j) = Za.col(pick_a(rng)) + 0.2 * ell * z;
        break;
      case Draw::NearData:
        b.col(j) = X.col(pick_x(rng)) + 0.2 * ell * z;
        break;
      case Draw::Mixed:
        b.col(j) = u(rng) < 0.5 ? Eigen::Matrix<double, D, 1>(Za.col(pick_a(rng)))
                                : Eigen::Matrix<double, D, 1>(X.col(pick_x(rng)));
        break;
      case Draw::NearDuplicates:
        b.col(j) = j % 2 == 0 || j == 0
                       ? Eigen::Matrix<double, D, 1>(X.col(pick_x(rng)) + 0.3 * z)
                       : Eigen::Matrix<double, D, 1>(b.col(j - 1) + 1e-4 * ell * z);
        break;
      case Draw::Collapsed:
        b.col(j) = j < 3 ? Eigen::Matrix<double, D, 1>(X.col(pick_x(rng)))
                         : Eigen::Matrix<double, D, 1>(b.col(j % 3) + 1e-7 * ell * z);
        break;
    }
  }
  return b;
}

constexpr int kJitters = 4;
constexpr double kJitter[kJitters] = {1e-6, 1e-8, 1e-12, 0.0};  // production, smaller, tiny, none

// cond(K_bb + eps sf2 I), dense.
template <int D, int M>
double condition_number(const GpHyperparameters<D>& h, const Eigen::Matrix<double, D, M>& b,
                        double eps) {
  Eigen::MatrixXd K(M, M);
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j)
      K(i, j) =
          h.kernel(Eigen::Matrix<double, D, 1>(b.col(i)), Eigen::Matrix<double, D, 1>(b.col(j)));
  K.diagonal().array() += eps * h.kernel.signal_variance();
  return ogpoe::test::symmetric_condition_number(K);
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", v);
  return buf;
}

struct Worst {
  double excess = -1e300;  // max over draws of F - log Z_approx (<= round-off if F is a bound)
  std::string where;
};

// One scenario: an old posterior from a first batch (at inducing inputs Za, jitter eps_old),
// then a second batch; F(b) <= log Z_approx over many random b and seeds, at each jitter.
template <int D, int M>
void bound_never_exceeds_exact(int n1, int n2, unsigned seeds, int draws_per_kind, double ell,
                               bool ordered) {
  using Bound = OnlineBound<D, M, 1, 200>;
  static Bound bound;
  Worst worst[kJitters], worst_ill[kJitters];
  for (unsigned seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed * 104729u + static_cast<unsigned>(D * 1000 + M));
    std::normal_distribution<double> nd(0.0, 1.0);
    GpHyperparameters<D> h;
    h.kernel.log_sf2 = 0.3 * nd(rng);
    h.kernel.log_ell.setConstant(std::log(ell));
    h.log_sn2 = std::log(0.01 + 0.05 * std::fabs(nd(rng)));
    // Two batches; `ordered`: a trajectory (consecutive points close), as on the robot stream.
    auto make_batch = [&](int n, double shift, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
      X.resize(D, n);
      y.resize(n);
      double x[D];  // a plain array: GCC 12 misreads a vectorised copy of a 2- or 3-vector
      for (int d = 0; d < D; ++d) x[d] = shift + nd(rng);
      for (int i = 0; i < n; ++i) {
        if (ordered) {
          for (int d = 0; d < D; ++d) x[d] += 0.15 * nd(rng);
        } else {
          for (int d = 0; d < D; ++d) x[d] = shift + 1.5 * nd(rng);
        }
        double sum = 0.0;
        for (int d = 0; d < D; ++d) {
          X(d, i) = x[d];
          sum += x[d];
        }
        y(i) = std::sin(1.3 * sum) + 0.1 * nd(rng);
      }
    };
    Eigen::MatrixXd X1, X2;
    Eigen::VectorXd y1, y2;
    make_batch(n1, -0.5, X1, y1);
    make_batch(n2, 0.5, X2, y2);
    // Old inducing inputs: half on the first batch, half anywhere.
    Eigen::Matrix<double, D, M> Za;
    std::uniform_int_distribution<int> pick1(0, n1 - 1);
    for (int j = 0; j < M; ++j) {
      if (j % 2 == 0) {
        Za.col(j) = X1.col(pick1(rng));
        for (int d = 0; d < D; ++d) Za(d, j) += 0.05 * nd(rng);
      } else {
        for (int d = 0; d < D; ++d) Za(d, j) = 1.5 * nd(rng);
      }
    }
    for (const double eps_old : {1e-6, 1e-10}) {
      ASSERT_EQ(bound.set_batch(X1.data(), y1.data(), n1), ogpoe::Status::Ok);
      bound.clear_old_posterior();
      double F1 = 0.0;
      ASSERT_TRUE(bound.evaluate(h, Za, eps_old, F1, nullptr));
      typename Bound::Posterior post;
      bound.posterior(post);
      ASSERT_EQ(bound.set_batch(X2.data(), y2.data(), n2), ogpoe::Status::Ok);
      bound.set_old_posterior(Za, post.P, post.H, post.const_term);
      const Eigen::Matrix<double, M, 1> Ha = post.H.col(0);
      const double logZ =
          static_cast<double>(exact_log_evidence<D, M>(h, Za, post.P, Ha, post.const_term, X2, y2));
      const double tol = 1e-7 * std::fabs(logZ) + 1e-7;
      for (const Draw kind : {Draw::Uniform, Draw::NearOld, Draw::NearData, Draw::Mixed,
                              Draw::NearDuplicates, Draw::Collapsed}) {
        for (int t = 0; t < draws_per_kind; ++t) {
          const auto b = draw_b<D, M>(kind, rng, Za, X2, ell);
          for (int e = 0; e < kJitters; ++e) {
            const double eps = kJitter[e];
            double F = 0.0;
            if (!bound.evaluate(h, b, eps, F, nullptr)) continue;  // K_bb not factorisable
            const double excess = F - logZ;
            // Below ~1e10 the factorisation of K_bb + eps sf2 I is accurate to ~1e-6 relative;
            // above, the evaluated F is round-off (zero jitter and duplicated inducing inputs).
            const double cond = condition_number<D, M>(h, b, eps);
            Worst& w = cond < 1e10 ? worst[e] : worst_ill[e];
            if (excess > w.excess) {
              w.excess = excess;
              w.where = std::string(name(kind)) + " seed " + std::to_string(seed) + " eps_old " +
                        std::to_string(eps_old) + " cond " + sci(cond);
            }
            if (cond < 1e10) {
              ASSERT_LE(F, logZ + tol)
                  << "F exceeds log Z_approx by " << excess << ": " << name(kind) << " draw " << t
                  << " seed " << seed << " jitter " << eps << " old jitter " << eps_old
                  << " cond(K_bb) " << cond << " D=" << D << " M=" << M;
            }
          }
        }
      }
      // b = a (as separate variables, K_ba = k(Z_a, Z_a)) is a valid b too.
      double Fa = 0.0;
      ASSERT_TRUE(bound.evaluate(h, Za, 1e-6, Fa, nullptr));
      EXPECT_LE(Fa, logZ + tol) << "b = a, seed " << seed;
    }
  }
  for (int e = 0; e < kJitters; ++e) {
    std::printf("D=%d M=%d jitter %.0e: max F - log Z_approx %.3e (%s); cond > 1e10: %.3e (%s)\n",
                D, M, kJitter[e], worst[e].excess, worst[e].where.c_str(), worst_ill[e].excess,
                worst_ill[e].where.c_str());
    ::testing::Test::RecordProperty("worst_excess_" + std::to_string(e),
                                    std::to_string(worst[e].excess));
  }
}

TEST(OnlineBoundVsExact, D1M10NeverExceedsLogEvidence) {
  bound_never_exceeds_exact<1, 10>(30, 25, 20, 6, 0.7, false);
}
TEST(OnlineBoundVsExact, D1M10OrderedStream) {
  bound_never_exceeds_exact<1, 10>(40, 40, 20, 6, 1.0, true);
}
TEST(OnlineBoundVsExact, D2M20NeverExceedsLogEvidence) {
  bound_never_exceeds_exact<2, 20>(40, 30, 12, 5, 1.0, false);
}
TEST(OnlineBoundVsExact, D3M20OrderedStream) {
  bound_never_exceeds_exact<3, 20>(60, 50, 10, 5, 1.5, true);
}
TEST(OnlineBoundVsExact, D3M20LongLengthscale) {
  bound_never_exceeds_exact<3, 20>(50, 50, 8, 5, 4.0, true);
}

// Tightness: when the Nystrom approximation through b is exact on [f(Z_a); f(X)], F(b) equals
// log Z_approx. Here b = Z_a (separate variables, not shared) and the batch lies on Z_a's
// points, so Q = K on every point the model touches; at zero jitter the gap closes.
template <int D, int M>
void tight_when_nystrom_exact(unsigned seeds) {
  using Bound = OnlineBound<D, M, 1, 200>;
  static Bound bound;
  for (unsigned seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed + 17u * static_cast<unsigned>(D));
    std::normal_distribution<double> nd(0.0, 1.0);
    GpHyperparameters<D> h;
    h.kernel.log_sf2 = 0.2 * nd(rng);
    h.kernel.log_ell.setConstant(std::log(0.6));
    h.log_sn2 = std::log(0.05);
    Eigen::Matrix<double, D, M> Za;
    for (int j = 0; j < M; ++j)
      for (int d = 0; d < D; ++d) Za(d, j) = 2.0 * nd(rng);
    std::uniform_int_distribution<int> pick(0, M - 1);
    auto batch_on_Za = [&](int n, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
      X.resize(D, n);
      y.resize(n);
      for (int i = 0; i < n; ++i) {
        X.col(i) = Za.col(pick(rng));
        y(i) = std::sin(X.col(i).sum()) + 0.2 * nd(rng);
      }
    };
    Eigen::MatrixXd X1, X2;
    Eigen::VectorXd y1, y2;
    batch_on_Za(30, X1, y1);
    batch_on_Za(25, X2, y2);
    ASSERT_EQ(bound.set_batch(X1.data(), y1.data(), 30), ogpoe::Status::Ok);
    bound.clear_old_posterior();
    double F1 = 0.0;
    ASSERT_TRUE(bound.evaluate(h, Za, 0.0, F1, nullptr));
    typename Bound::Posterior post;
    bound.posterior(post);
    ASSERT_EQ(bound.set_batch(X2.data(), y2.data(), 25), ogpoe::Status::Ok);
    bound.set_old_posterior(Za, post.P, post.H, post.const_term);
    const Eigen::Matrix<double, M, 1> Ha = post.H.col(0);
    const double logZ =
        static_cast<double>(exact_log_evidence<D, M>(h, Za, post.P, Ha, post.const_term, X2, y2));
    // A permutation of Z_a is the same set of inducing variables: the same F.
    Eigen::Matrix<double, D, M> b;
    for (int j = 0; j < M; ++j) b.col(j) = Za.col((j * 7 + 3) % M);
    double F = 0.0;
    ASSERT_TRUE(bound.evaluate(h, b, 0.0, F, nullptr));
    EXPECT_NEAR(F, logZ, 1e-7 * std::fabs(logZ) + 1e-7) << "seed " << seed;
    // At the production jitter the gap is O(eps), and never negative.
    ASSERT_TRUE(bound.evaluate(h, b, 1e-6, F, nullptr));
    EXPECT_LE(F, logZ + 1e-7 * std::fabs(logZ) + 1e-7) << "seed " << seed;
    EXPECT_GT(F, logZ - 1e-2) << "seed " << seed;
  }
}

TEST(OnlineBoundVsExact, D1M10TightWhenNystromIsExact) {
  tight_when_nystrom_exact<1, 10>(10);
}
TEST(OnlineBoundVsExact, D2M20TightWhenNystromIsExact) {
  tight_when_nystrom_exact<2, 20>(10);
}

// 1-D, long lengthscale: M = 10 inducing inputs anywhere on the data's range explain the whole
// function (Nystrom nearly exact), so every such b gives F within a small gap of log Z_approx.
TEST(OnlineBoundVsExact, D1LongLengthscaleNearlyTightForAnySpreadB) {
  constexpr int D = 1, M = 10;
  static OnlineBound<D, M, 1, 200> bound;
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed + 991u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> nd(0.0, 1.0);
    GpHyperparameters<D> h;
    h.kernel.log_sf2 = 0.0;
    h.kernel.log_ell(0) = std::log(3.0);
    h.log_sn2 = std::log(0.01);
    Eigen::Matrix<double, D, M> Za;
    for (int j = 0; j < M; ++j) Za(0, j) = -1.0 + 2.0 * j / (M - 1) + 0.05 * nd(rng);
    Eigen::MatrixXd X1(D, 40), X2(D, 40);
    Eigen::VectorXd y1(40), y2(40);
    for (int i = 0; i < 40; ++i) {
      X1(0, i) = u(rng);
      X2(0, i) = u(rng);
      y1(i) = std::sin(X1(0, i)) + 0.1 * nd(rng);
      y2(i) = std::sin(X2(0, i)) + 0.1 * nd(rng);
    }
    ASSERT_EQ(bound.set_batch(X1.data(), y1.data(), 40), ogpoe::Status::Ok);
    bound.clear_old_posterior();
    double F1 = 0.0;
    ASSERT_TRUE(bound.evaluate(h, Za, 1e-6, F1, nullptr));
    typename OnlineBound<D, M, 1, 200>::Posterior post;
    bound.posterior(post);
    ASSERT_EQ(bound.set_batch(X2.data(), y2.data(), 40), ogpoe::Status::Ok);
    bound.set_old_posterior(Za, post.P, post.H, post.const_term);
    const Eigen::Matrix<double, M, 1> Ha = post.H.col(0);
    const double logZ =
        static_cast<double>(exact_log_evidence<D, M>(h, Za, post.P, Ha, post.const_term, X2, y2));
    for (int t = 0; t < 10; ++t) {
      Eigen::Matrix<double, D, M> b;
      for (int j = 0; j < M; ++j) b(0, j) = -1.2 + 2.4 * (j + 0.5 * u(rng) + 0.5) / M;
      double F = 0.0;
      ASSERT_TRUE(bound.evaluate(h, b, 1e-6, F, nullptr));
      EXPECT_LE(F, logZ + 1e-7 * std::fabs(logZ) + 1e-7) << "seed " << seed;
      EXPECT_GT(F, logZ - 0.05) << "seed " << seed << " draw " << t;
    }
  }
}

}  // namespace
