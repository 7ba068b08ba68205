// The exact-GP hyperparameter fit of the reservoir (sparse_gp/exact_hyper_fit.hpp): its NLML
// against a dense Eigen evaluation of GPML eq. 2.30, its gradient against central differences
// over seeds, the fit against known generating hyperparameters, and the optional prior.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "ogpoe/sparse_gp/exact_hyper_fit.hpp"

namespace {

constexpr int kD = 3, kR = 2, kN = 40;
using Fit = ogpoe::ExactHyperFit<kD, kR, kN>;
// A solver larger than theta, as the model lends its expert trainer's: the extra coordinates are
// held at 0.
constexpr int kSolver = kD + 2 + 4;
using Vec = Eigen::Matrix<double, kSolver, 1>;

struct Solver {
  ogpoe::Lbfgsb<kSolver> lbfgsb;
  Vec x, lower, upper;
  ogpoe::Status fit(Fit& f, const double* X, const double* Y, int n,
                    const ogpoe::ExpertFitOptions& o, ogpoe::GpHyperparameters<kD>& theta,
                    int evals = 60) {
    return f.fit(X, Y, n, o, theta, lbfgsb, x, lower, upper, evals);
  }
};

struct Data {
  Eigen::Matrix<double, kD, kN> X;
  Eigen::Matrix<double, kR, kN> Y;
};

Data make_data(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Data d;
  d.X.setZero();
  d.Y.setZero();
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kD; ++k) d.X(k, i) = g(rng);
    d.Y(0, i) = std::sin(d.X(0, i)) + 0.1 * g(rng);
    d.Y(1, i) = 0.5 * d.X(1, i) * d.X(2, i) + 0.1 * g(rng);
  }
  return d;
}

// GPML eq. 2.30 with Eigen's dense Cholesky, summed over the R outputs, divided by n R.
double reference_nlml(const Data& d, int n, const Eigen::Matrix<double, kD + 2, 1>& x,
                      double jitter) {
  const double sf2 = std::exp(x(0)), sn2 = std::exp(x(kD + 1));
  Eigen::MatrixXd K(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double r2 = 0.0;
      for (int k = 0; k < kD; ++k) {
        const double diff = (d.X(k, i) - d.X(k, j)) / std::exp(x(1 + k));
        r2 += diff * diff;
      }
      K(i, j) = sf2 * std::exp(-0.5 * r2) + (i == j ? sn2 + jitter * sf2 : 0.0);
    }
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  double v = 0.0;
  for (int r = 0; r < kR; ++r) {
    const Eigen::VectorXd y = d.Y.row(r).head(n).transpose();
    v += 0.5 * y.dot(llt.solve(y));
  }
  const double logdet = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  v += 0.5 * kR * logdet + 0.5 * n * kR * std::log(2.0 * M_PI);
  return v / (static_cast<double>(n) * kR);
}

TEST(ExactHyperFit, NlmlMatchesDenseCholeskyAndGradientMatchesFiniteDifferences) {
  static Fit fit;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (unsigned seed = 0; seed < 12; ++seed) {
    const int n = 5 + static_cast<int>(seed) * 3;  // 5 .. 38 rows
    const Data d = make_data(seed, n);
    Eigen::Matrix<double, kD + 2, 1> x;
    for (int i = 0; i < kD + 2; ++i) x(i) = 0.5 * u(rng);
    x(kD + 1) = -3.0 + u(rng);
    // fit() sets the data; zero evaluations leaves theta where it is.
    ogpoe::GpHyperparameters<kD> theta;
    ogpoe::ExpertFitOptions o;
    static Solver solver;
    ASSERT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), n, o, theta, 1), ogpoe::Status::Ok);
    Eigen::Matrix<double, kD + 2, 1> g, gd;
    const double f = fit.nlml(x, g);
    EXPECT_NEAR(f, reference_nlml(d, n, x, o.jitter_relative), 1e-10 * (1.0 + std::fabs(f)))
        << "seed " << seed;
    for (int i = 0; i < kD + 2; ++i) {
      const double h = 1e-5;
      Eigen::Matrix<double, kD + 2, 1> xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      const double fd = (fit.nlml(xp, gd) - fit.nlml(xm, gd)) / (2.0 * h);
      EXPECT_NEAR(g(i), fd, 1e-6 * (1.0 + std::fabs(fd))) << "seed " << seed << " coordinate " << i;
    }
  }
}

// Data drawn from a GP with known theta: the fit lowers the NLML and recovers the scale of the
// relevant lengthscale, the noise and the irrelevant input (a long lengthscale).
TEST(ExactHyperFit, RecoversGeneratingHyperparameters) {
  static Fit fit;
  constexpr int n = kN;
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Data d;
  d.Y.setZero();
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kD; ++k) d.X(k, i) = 2.0 * g(rng);
    // f depends on x0 (l ~ 1) and x1 (l ~ 2), not on x2; noise sd 0.05.
    d.Y(0, i) = std::sin(d.X(0, i)) + 0.5 * std::cos(0.5 * d.X(1, i)) + 0.05 * g(rng);
    d.Y(1, i) = std::cos(d.X(0, i)) - 0.5 * std::sin(0.5 * d.X(1, i)) + 0.05 * g(rng);
  }
  ogpoe::GpHyperparameters<kD> theta;
  theta.kernel.log_sf2 = 0.0;
  theta.kernel.log_ell.setZero();
  theta.log_sn2 = std::log(0.1);
  ogpoe::ExpertFitOptions o;
  Eigen::Matrix<double, kD + 2, 1> x0, x1, grad;
  x0 << theta.kernel.log_sf2, theta.kernel.log_ell, theta.log_sn2;
  static Solver solver;
  ASSERT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), n, o, theta, 200), ogpoe::Status::Ok);
  for (int i = kD + 2; i < kSolver; ++i) EXPECT_EQ(solver.x(i), 0.0) << "borrowed coordinate";
  x1 << theta.kernel.log_sf2, theta.kernel.log_ell, theta.log_sn2;
  EXPECT_LT(fit.nlml(x1, grad), fit.nlml(x0, grad));
  const double l0 = std::exp(theta.kernel.log_ell(0)), l1 = std::exp(theta.kernel.log_ell(1));
  const double l2 = std::exp(theta.kernel.log_ell(2));
  EXPECT_GT(l0, 0.4);
  EXPECT_LT(l0, 3.0);
  EXPECT_GT(l1, l0);
  EXPECT_GT(l2, 3.0 * l0) << "the irrelevant input gets a long lengthscale";
  EXPECT_LT(std::exp(theta.log_sn2), 0.05);  // true noise variance 0.0025
}

// The prior on log theta (set_prior; the reservoir fit's ExpertFitOptions::log_prior_std): the
// objective is the NLML plus 1/2 |x - mu|^2 / s^2, both over n R; its gradient matches central
// differences; a tight prior holds the fit at its mean, a loose one lets the data decide.
TEST(ExactHyperFit, ThePriorAddsItsPenaltyAndGradientAndPullsTheFitToItsMean) {
  static Fit fit;
  static Solver solver;
  const int n = 30;
  const Data d = make_data(5, n);
  ogpoe::GpHyperparameters<kD> mean;
  mean.kernel.log_sf2 = 0.3;
  mean.kernel.log_ell << 0.2, -0.1, 0.4;
  mean.log_sn2 = -2.0;
  ogpoe::ExpertFitOptions o;
  ogpoe::GpHyperparameters<kD> theta = mean;
  ASSERT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), n, o, theta, 1), ogpoe::Status::Ok);
  Eigen::Matrix<double, kD + 2, 1> x, mu, g0, g1, gd;
  x << 0.1, 0.5, -0.3, 0.0, -3.0;
  mu << mean.kernel.log_sf2, mean.kernel.log_ell, mean.log_sn2;
  const double s = 0.7;
  const double f0 = fit.nlml(x, g0);
  fit.set_prior(mean, s);
  const double f1 = fit.nlml(x, g1);
  const double scale = 1.0 / (n * kR);
  EXPECT_NEAR(f1 - f0, 0.5 * (x - mu).squaredNorm() / (s * s) * scale, 1e-12);
  for (int i = 0; i < kD + 2; ++i) {
    EXPECT_NEAR(g1(i) - g0(i), (x(i) - mu(i)) / (s * s) * scale, 1e-12) << i;
    const double h = 1e-5;
    Eigen::Matrix<double, kD + 2, 1> xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (fit.nlml(xp, gd) - fit.nlml(xm, gd)) / (2.0 * h);
    EXPECT_NEAR(g1(i), fd, 1e-6 * (1.0 + std::fabs(fd))) << "coordinate " << i;
  }
  // Tight (s = 1e-3): the fit stays at the mean. Off again (s = 0): the ML fit moves away.
  fit.set_prior(mean, 1e-3);
  theta = mean;
  theta.log_sn2 = -4.0;  // start away from the mean
  ASSERT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), n, o, theta, 100), ogpoe::Status::Ok);
  EXPECT_NEAR(theta.log_sn2, mean.log_sn2, 1e-2);
  EXPECT_NEAR(theta.kernel.log_ell(0), mean.kernel.log_ell(0), 1e-2);
  fit.set_prior(mean, 0.0);
  theta = mean;
  ASSERT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), n, o, theta, 100), ogpoe::Status::Ok);
  EXPECT_GT(std::fabs(theta.log_sn2 - mean.log_sn2), 0.5) << "the data's noise is 0.01, not e^-2";
}

TEST(ExactHyperFit, BadArgumentsChangeNothing) {
  static Fit fit;
  const Data d = make_data(1, 10);
  ogpoe::GpHyperparameters<kD> theta, before;
  ogpoe::ExpertFitOptions o;
  static Solver solver;
  EXPECT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), 1, o, theta), ogpoe::Status::InvalidArgument);
  EXPECT_EQ(solver.fit(fit, d.X.data(), d.Y.data(), kN + 1, o, theta),
            ogpoe::Status::InvalidArgument);
  EXPECT_EQ(theta.log_sn2, before.log_sn2);
}

}  // namespace
