// Hyperparameters of the whole map from a small uniform sample of the stream: the exact GP's
// negative log marginal likelihood (GPML eq. 2.30, 5.9) over n <= N rows, minimised over
// log theta = (log sf2, log l_1..l_D, log sn2) by the project's L-BFGS-B. docs/math.md section 7
// (eqs. H1-H3) derives the gradient. Plain arrays and loops: no N x N Eigen object (above Eigen's
// fixed-size limit at N = 100 in lib/'s strict build), no heap; O(N^3) per evaluation.
// The sparse batch bound is no substitute here: with M < n it over-estimates the noise and the
// lengthscales (docs/results/robots.md).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/sparse_gp/types.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

template <int D, int R, int N>
class ExactHyperFit {
 public:
  static constexpr int kHyper = D + 2;
  using Vec = Eigen::Matrix<double, kHyper, 1>;

  /// Fits theta on X (D x n column-major) and Y (R x n column-major, the R outputs share the
  /// kernel) from `theta` (updated in place on success), within the bounds of `o`
  /// (infinite bounds are clamped to e^{+-20}). Returns InvalidArgument for n outside [2, N],
  /// OptimizerFailed when no finite NLML was found; theta is then unchanged.
  /// The solver and its vectors are the caller's: any L-BFGS-B with NOpt >= D + 2 variables, the
  /// coordinates beyond theta held at 0. ReservoirFit passes one of the expert trainer's size, so
  /// that no second solver size is compiled (docs/CONTRIBUTING.md, "Build time").
  template <int NOpt>
  Status fit(const double* X, const double* Y, int n, const ExpertFitOptions& o,
             GpHyperparameters<D>& theta, Lbfgsb<NOpt>& solver, Eigen::Matrix<double, NOpt, 1>& x,
             Eigen::Matrix<double, NOpt, 1>& lower, Eigen::Matrix<double, NOpt, 1>& upper,
             int max_evaluations = 60) noexcept {
    static_assert(NOpt >= kHyper, "the solver needs room for theta");
    using Big = Eigen::Matrix<double, NOpt, 1>;
    if (n < 2 || n > N) return Status::InvalidArgument;
    X_ = X;
    Y_ = Y;
    n_ = n;
    jitter_ = o.jitter_relative;
    auto lg = [](double v) { return std::log(std::fmin(std::fmax(v, 2e-9), 4.8e8)); };
    x.setZero();
    lower.setZero();
    upper.setZero();
    Vec start;
    pack(theta, start);
    x.template head<kHyper>() = start;
    lower(0) = lg(o.signal_variance_lower);
    upper(0) = lg(o.signal_variance_upper);
    lower.template segment<D>(1).setConstant(lg(o.lengthscale_lower));
    upper.template segment<D>(1).setConstant(lg(o.lengthscale_upper));
    lower(D + 1) = lg(o.noise_variance_lower);
    upper(D + 1) = lg(o.noise_variance_upper);
    LbfgsbOptions lo;
    lo.max_evaluations = max_evaluations;
    lo.max_iterations = max_evaluations;
    auto objective = [this](const Big& xb, Big& gb) noexcept {
      Vec gh;
      const double f = nlml(xb.template head<kHyper>(), gh);
      gb.setZero();
      gb.template head<kHyper>() = gh;
      return f;
    };
    const LbfgsbResult res = solver.minimize(objective, x, lower, upper, lo);
    if (!std::isfinite(res.f) || res.status == LbfgsbStatus::NonFinite ||
        res.status == LbfgsbStatus::InvalidBounds)
      return Status::OptimizerFailed;
    const Vec best = x.template head<kHyper>();
    Vec g;
    const double f = nlml(best, g);
    if (!std::isfinite(f)) return Status::OptimizerFailed;
    unpack(best, theta);
    value_ = f;
    evaluations_ = res.evaluations;
    return Status::Ok;
  }

  /// NLML / (n R) at log theta x and its gradient (eqs. H1-H3); NaN when K is not positive
  /// definite. Public for the gradient test.
  double nlml(const Vec& x, Vec& g) noexcept;

  /// A Gaussian prior on log theta centred on `mean` with standard deviation `std` per component
  /// (MAP instead of ML-II: the objective adds 1/2 |log theta - log mean|^2 / std^2, over n R like
  /// the NLML); std <= 0: none (the default).
  void set_prior(const GpHyperparameters<D>& mean, double std) noexcept {
    pack(mean, prior_mean_);
    prior_precision_ = std > 0.0 ? 1.0 / (std * std) : 0.0;
  }
  int evaluations() const noexcept { return evaluations_; }
  /// NLML / (n R) at the theta of the last successful fit.
  double value() const noexcept { return value_; }

 private:
  static void pack(const GpHyperparameters<D>& t, Vec& x) noexcept {
    x(0) = t.kernel.log_sf2;
    x.template segment<D>(1) = t.kernel.log_ell;
    x(D + 1) = t.log_sn2;
  }
  static void unpack(const Vec& x, GpHyperparameters<D>& t) noexcept {
    t.kernel.log_sf2 = x(0);
    t.kernel.log_ell = x.template segment<D>(1);
    t.log_sn2 = x(D + 1);
  }
  double& at(double* m, int i, int j) noexcept {
    return m[static_cast<std::size_t>(j) * N + static_cast<std::size_t>(i)];
  }
  static double* col(double* m, int j) noexcept { return m + static_cast<std::size_t>(j) * N; }

  const double* X_ = nullptr;
  const double* Y_ = nullptr;
  int n_ = 0;
  int evaluations_ = 0;
  double value_ = 0.0;
  double jitter_ = 1e-6;
  Vec prior_mean_ = Vec::Zero();
  double prior_precision_ = 0.0;
  double Kf_[static_cast<std::size_t>(N) * N];  ///< signal part sf2 exp(-r^2/2)
  double L_[static_cast<std::size_t>(N) * N];   ///< Cholesky factor L, then L^-1 in place
  double alpha_[static_cast<std::size_t>(N) * R];
  double work_[static_cast<std::size_t>(N)];  ///< one column of L^-1 while it is solved
  double inv_ell2_[static_cast<std::size_t>(D)];
};

template <int D, int R, int N>
double ExactHyperFit<D, R, N>::nlml(const Vec& x, Vec& g) noexcept {
  const int n = n_;
  const double sf2 = std::exp(x(0)), sn2 = std::exp(x(D + 1));
  for (int d = 0; d < D; ++d) inv_ell2_[d] = std::exp(-2.0 * x(1 + d));
  // K = Kf + (sn2 + jitter sf2) I (eq. H1), lower triangle.
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      double r2 = 0.0;
      for (int d = 0; d < D; ++d) {
        const double diff = X_[i * D + d] - X_[j * D + d];
        r2 += diff * diff * inv_ell2_[d];
      }
      const double k = sf2 * std::exp(-0.5 * r2);
      at(Kf_, i, j) = k;
      at(L_, i, j) = i == j ? k + sn2 + jitter_ * sf2 : k;
    }
  }
  // Every loop below runs down a column (contiguous in the column-major arrays), so that it
  // vectorises: at n = 400 the row-wise versions were several times slower.
  // In-place Cholesky (lower), left-looking: column j -= L_jk x column k for k < j, then scaled.
  double logdet = 0.0;
  for (int j = 0; j < n; ++j) {
    double* cj = col(L_, j);
    for (int k = 0; k < j; ++k) {
      const double* ck = col(L_, k);
      const double ljk = ck[j];
      for (int i = j; i < n; ++i) cj[i] -= ljk * ck[i];
    }
    const double djj = cj[j];
    if (!(djj > 0.0) || !std::isfinite(djj)) {
      g.setZero();
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double ljj = std::sqrt(djj);
    cj[j] = ljj;
    logdet += 2.0 * std::log(ljj);
    for (int i = j + 1; i < n; ++i) cj[i] /= ljj;
  }
  // alpha = K^-1 y per output (forward substitution by columns, back substitution by dot
  // products down the columns of L); data fit term.
  double fit = 0.0;
  for (int r = 0; r < R; ++r) {
    double* a = alpha_ + static_cast<std::size_t>(r) * N;
    for (int i = 0; i < n; ++i) a[i] = Y_[i * R + r];
    for (int k = 0; k < n; ++k) {
      const double* ck = col(L_, k);
      a[k] /= ck[k];
      const double ak = a[k];
      for (int i = k + 1; i < n; ++i) a[i] -= ck[i] * ak;
    }
    for (int i = 0; i < n; ++i) fit += a[i] * a[i];
    for (int i = n - 1; i >= 0; --i) {
      double v = a[i];
      for (int k = i + 1; k < n; ++k) v -= at(L_, k, i) * a[k];
      a[i] = v / at(L_, i, i);
    }
  }
  constexpr double kLog2Pi = 1.8378770664093453;
  const double value = 0.5 * fit + 0.5 * R * logdet + 0.5 * n * R * kLog2Pi;
  // L^-1 in place (lower), then K^-1 = L^-T L^-1. Column j of L^-1 is L^-1 e_j, solved forward
  // by columns into work_; it needs L's columns k >= j only, so it may then replace column j.
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) work_[i] = i == j ? 1.0 : 0.0;
    for (int k = j; k < n; ++k) {
      const double* ck = col(L_, k);
      work_[k] /= ck[k];
      const double xk = work_[k];
      for (int i = k + 1; i < n; ++i) work_[i] -= ck[i] * xk;
    }
    double* cj = col(L_, j);
    for (int i = j; i < n; ++i) cj[i] = work_[i];
  }
  // W = R K^-1 - sum_r alpha_r alpha_r' (eq. H2) entry by entry, straight into the gradient.
  g.setZero();
  double trace_w = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      double kinv = 0.0;  // (L^-T L^-1)_ij = sum_{k >= i} Linv_ki Linv_kj
      for (int k = i; k < n; ++k) kinv += at(L_, k, i) * at(L_, k, j);
      double w = R * kinv;
      for (int r = 0; r < R; ++r) {
        const double* a = alpha_ + static_cast<std::size_t>(r) * N;
        w -= a[i] * a[j];
      }
      const double weight = i == j ? 0.5 : 1.0;  // the upper triangle mirrors the lower
      const double wk = weight * w * at(Kf_, i, j);
      // eq. H3: dNLML = 1/2 tr(W dK).
      g(0) += wk * (1.0 + (i == j ? jitter_ : 0.0));
      if (i != j) {
        for (int d = 0; d < D; ++d) {
          const double diff = X_[i * D + d] - X_[j * D + d];
          g(1 + d) += wk * diff * diff * inv_ell2_[d];
        }
      }
      if (i == j) trace_w += w;
    }
  }
  g(D + 1) = 0.5 * sn2 * trace_w;
  double prior = 0.0;
  if (prior_precision_ > 0.0) {
    const Vec dx = x - prior_mean_;
    prior = 0.5 * prior_precision_ * dx.squaredNorm();
    g += prior_precision_ * dx;
  }
  const double scale = 1.0 / (static_cast<double>(n) * R);
  g *= scale;
  return (value + prior) * scale;
}

}  // namespace ogpoe
