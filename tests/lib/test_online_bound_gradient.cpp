// The online free energy's hand-derived gradient (Bui et al. 2017; docs/math.md) against central
// finite differences, for a first batch (Titsias 2009) and an online batch with an old posterior,
// at four shipped shapes (ogpoe::shapes: the production code, compiled once).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/2x20x1x200.hpp"
#include "ogpoe/shapes/3x20x1x200.hpp"
#include "ogpoe/shapes/6x25x3x200.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"
#include "online_bound_fixtures.hpp"

namespace {

using ogpoe::GpHyperparameters;
using ogpoe::OnlineBound;
using namespace ogpoe::test;

template <int D, int M, int R, int MaxN>
struct Problem {
  using Bound = OnlineBound<D, M, R, MaxN>;
  Eigen::Matrix<double, D, MaxN> X;
  Eigen::Matrix<double, R, MaxN> Y;
  int n;
};

template <int D, int M, int R, int MaxN>
double bound_value(OnlineBound<D, M, R, MaxN>& b, const GpHyperparameters<D>& h,
                   const Eigen::Matrix<double, D, M>& Z, double jitter) {
  double F = 0.0;
  EXPECT_TRUE(b.evaluate(h, Z, jitter, F, nullptr));
  return F;
}

// Checks every component of the analytic gradient against central differences.
template <int D, int M, int R, int MaxN>
void check_gradient(OnlineBound<D, M, R, MaxN>& b, const GpHyperparameters<D>& h,
                    const Eigen::Matrix<double, D, M>& Z, unsigned seed) {
  constexpr double jitter = 1e-6;
  typename OnlineBound<D, M, R, MaxN>::Gradient g;
  double F = 0.0;
  ASSERT_TRUE(b.evaluate(h, Z, jitter, F, &g));
  const double step = 1e-5;
  auto expect_close = [&](double analytic, double plus, double minus, const char* what, int i) {
    const double fd = (plus - minus) / (2.0 * step);
    EXPECT_NEAR(analytic, fd, 1e-5 * std::fmax(1.0, std::fabs(fd)))
        << what << "[" << i << "] seed " << seed << " D=" << D << " M=" << M << " R=" << R;
  };
  {
    auto hp = h, hm = h;
    hp.kernel.log_sf2 += step;
    hm.kernel.log_sf2 -= step;
    expect_close(g.log_sf2, bound_value(b, hp, Z, jitter), bound_value(b, hm, Z, jitter), "log_sf2",
                 0);
  }
  for (int d = 0; d < D; ++d) {
    auto hp = h, hm = h;
    hp.kernel.log_ell(d) += step;
    hm.kernel.log_ell(d) -= step;
    expect_close(g.log_ell(d), bound_value(b, hp, Z, jitter), bound_value(b, hm, Z, jitter),
                 "log_ell", d);
  }
  {
    auto hp = h, hm = h;
    hp.log_sn2 += step;
    hm.log_sn2 -= step;
    expect_close(g.log_sn2, bound_value(b, hp, Z, jitter), bound_value(b, hm, Z, jitter), "log_sn2",
                 0);
  }
  for (int i = 0; i < D * M; ++i) {
    Eigen::Matrix<double, D, M> Zp = Z, Zm = Z;
    Zp(i) += step;
    Zm(i) -= step;
    expect_close(g.Z(i), bound_value(b, h, Zp, jitter), bound_value(b, h, Zm, jitter), "Z", i);
  }
}

template <int D, int M, int R, int MaxN>
void gradient_suite(int n, unsigned seeds) {
  using Bound = OnlineBound<D, M, R, MaxN>;
  static Bound bound;  // large workspace: static storage
  for (unsigned seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed * 7919u + static_cast<unsigned>(D * 100 + M * 10 + R));
    const auto X = random_normal<Eigen::Matrix<double, D, MaxN>>(rng);
    const auto Y = random_normal<Eigen::Matrix<double, R, MaxN>>(rng);
    const auto Z = random_normal<Eigen::Matrix<double, D, M>>(rng);
    const auto h = random_hyper<D>(rng);
    ASSERT_EQ(bound.set_batch(X.data(), Y.data(), n), ogpoe::Status::Ok);
    bound.clear_old_posterior();
    check_gradient(bound, h, Z, seed);  // first batch: Titsias (2009)

    // Online: an old posterior from a first batch at other hyperparameters and inducing inputs.
    const auto h_old = random_hyper<D>(rng);
    const auto Za = random_normal<Eigen::Matrix<double, D, M>>(rng);
    double F = 0.0;
    ASSERT_TRUE(bound.evaluate(h_old, Za, 1e-6, F, nullptr));
    typename Bound::Posterior post;
    bound.posterior(post);
    const auto X2 = random_normal<Eigen::Matrix<double, D, MaxN>>(rng);
    const auto Y2 = random_normal<Eigen::Matrix<double, R, MaxN>>(rng);
    ASSERT_EQ(bound.set_batch(X2.data(), Y2.data(), n), ogpoe::Status::Ok);
    bound.set_old_posterior(Za, post.P, post.H, post.const_term);
    check_gradient(bound, h, Z, seed);
  }
}

TEST(OnlineBoundGradient, D1M10R1Padded) {
  gradient_suite<1, 10, 1, 200>(12, 10);
}
TEST(OnlineBoundGradient, D2M20R1LargerThanBatch) {
  gradient_suite<2, 20, 1, 200>(15, 5);
}
TEST(OnlineBoundGradient, D3M20R1) {
  gradient_suite<3, 20, 1, 200>(30, 4);
}
TEST(OnlineBoundGradient, D6M25R3) {
  gradient_suite<6, 25, 3, 200>(20, 3);
}

}  // namespace
