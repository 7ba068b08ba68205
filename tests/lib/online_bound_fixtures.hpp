// Random problems and an exact-GP reference for the sparse GP tests.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "ogpoe/sparse_gp/expert.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"

namespace ogpoe::test {

template <int D>
GpHyperparameters<D> random_hyper(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  GpHyperparameters<D> h;
  h.kernel.log_sf2 = u(rng);
  for (int d = 0; d < D; ++d) h.kernel.log_ell(d) = u(rng);
  h.log_sn2 = -2.0 + u(rng);
  return h;
}

template <class Mat>
Mat random_normal(std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> n(0.0, scale);
  Mat m;
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = n(rng);
  return m;
}

/// Installs the posterior of the bound's last evaluation into an expert (what the trainer's
/// commit does), for tests that bypass the optimiser.
template <int D, int M, int R, int MaxN>
void install(SparseGpExpert<D, M, R>& e, OnlineBound<D, M, R, MaxN>& bound,
             const GpHyperparameters<D>& theta, const Eigen::Matrix<double, D, M>& Z) {
  typename OnlineBound<D, M, R, MaxN>::Posterior post;
  bound.posterior(post);
  e.hyper = theta;
  e.Z = Z;
  e.P = post.P;
  e.H = post.H;
  e.const_term = post.const_term;
  e.alpha = post.alpha;
  e.Cvar = post.Cvar;
  e.refresh_prediction_geometry();
  e.has_posterior = true;
}

/// Exact GP regression (eq. 2 of the OGPoE paper) with dynamic Eigen: the reference.
struct ExactGp {
  Eigen::MatrixXd X;  // D x n
  Eigen::VectorXd y;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd alpha;

  template <int D>
  ExactGp(const GpHyperparameters<D>& h, const Eigen::MatrixXd& X_, const Eigen::VectorXd& y_)
      : X(X_), y(y_) {
    const Eigen::Index n = X.cols();
    Eigen::MatrixXd K(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        K(i, j) =
            h.kernel(Eigen::Matrix<double, D, 1>(X.col(i)), Eigen::Matrix<double, D, 1>(X.col(j)));
    K.diagonal().array() += h.noise_variance();
    llt.compute(K);
    alpha = llt.solve(y);
  }
  template <int D>
  double log_marginal(const GpHyperparameters<D>&) const {
    const double n = static_cast<double>(y.size());
    const Eigen::MatrixXd L = llt.matrixL();
    return -0.5 * y.dot(alpha) - L.diagonal().array().log().sum() - 0.5 * n * std::log(2 * M_PI);
  }
  template <int D>
  void predict(const GpHyperparameters<D>& h, const Eigen::Matrix<double, D, 1>& x, double& mean,
               double& var) const {
    Eigen::VectorXd k(X.cols());
    for (Eigen::Index i = 0; i < X.cols(); ++i)
      k(i) = h.kernel(x, Eigen::Matrix<double, D, 1>(X.col(i)));
    mean = k.dot(alpha);
    var = h.kernel.signal_variance() - k.dot(llt.solve(k));
  }
};

}  // namespace ogpoe::test
