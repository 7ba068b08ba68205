// The prediction cache of an expert and the O(M D + M^2) prediction from it (docs/math.md P1-P3).
// GpPredictor is the part of an expert that a real-time reader needs: a model snapshot is an
// array of these (runtime hand-off), so it is trivially copyable and holds no pointers.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "ogpoe/sparse_gp/types.hpp"

namespace ogpoe {
namespace detail {

/// mean = alpha' k(Z, x), V = sf2 - k' Cvar k, with Z stored pre-scaled by 1/l (P1-P3).
template <int D, int M, int R, class DX>
GpPrediction<R> predict_from_cache(double log_sf2, double log_sn2,
                                   const Eigen::Matrix<double, D, 1>& inverse_lengthscale,
                                   const Eigen::Matrix<double, D, M>& Z_scaled,
                                   const Eigen::Matrix<double, M, 1>& Z_scaled_sq,
                                   const Eigen::Matrix<double, M, R>& alpha,
                                   const Eigen::Matrix<double, M, M>& Cvar,
                                   const Eigen::MatrixBase<DX>& x) noexcept {
  GpPrediction<R> out;
  const double sf2 = std::exp(log_sf2);
  out.prior_variance = sf2;
  out.noise_variance = std::exp(log_sn2);
  const Eigen::Matrix<double, D, 1> xs = x.cwiseProduct(inverse_lengthscale);
  Eigen::Matrix<double, M, 1> k;
  k.noalias() = Z_scaled.transpose() * xs;
  // |z|^2 + |x|^2 - 2 z'x can round slightly below zero: clamp.
  k = (Z_scaled_sq.array() + xs.squaredNorm() - 2.0 * k.array()).max(0.0);
  k = (log_sf2 - 0.5 * k.array()).exp().matrix();
  out.mean.noalias() = alpha.transpose() * k;
  const double reduction = k.dot(Cvar * k);
  // Far from the data V(x) -> sf2; round-off must not make it non-positive.
  out.latent_variance = std::fmax(sf2 - reduction, 1e-12 * sf2);
  return out;
}

}  // namespace detail

template <int D, int M, int R>
struct GpPredictor {
  double log_sf2 = 0.0;
  double log_sn2 = 0.0;
  bool has_posterior = false;
  Eigen::Matrix<double, D, 1> inverse_lengthscale = Eigen::Matrix<double, D, 1>::Ones();
  Eigen::Matrix<double, D, M> Z_scaled = Eigen::Matrix<double, D, M>::Zero();
  Eigen::Matrix<double, M, 1> Z_scaled_sq = Eigen::Matrix<double, M, 1>::Zero();
  Eigen::Matrix<double, M, R> alpha = Eigen::Matrix<double, M, R>::Zero();
  Eigen::Matrix<double, M, M> Cvar = Eigen::Matrix<double, M, M>::Zero();

  /// Latent prediction at a (scaled) input; without a posterior, the prior.
  template <class DX>
  GpPrediction<R> predict(const Eigen::MatrixBase<DX>& x) const noexcept {
    if (!has_posterior) {
      GpPrediction<R> prior;
      prior.prior_variance = prior.latent_variance = std::exp(log_sf2);
      prior.noise_variance = std::exp(log_sn2);
      return prior;
    }
    return detail::predict_from_cache<D, M, R>(log_sf2, log_sn2, inverse_lengthscale, Z_scaled,
                                               Z_scaled_sq, alpha, Cvar, x);
  }

  /// Copies the cache of an expert (SparseGpExpert<D, M, R>).
  template <class Expert>
  void load(const Expert& e) noexcept {
    log_sf2 = e.hyper.kernel.log_sf2;
    log_sn2 = e.hyper.log_sn2;
    has_posterior = e.has_posterior;
    inverse_lengthscale = e.inverse_lengthscale;
    Z_scaled = e.Z_scaled;
    Z_scaled_sq = e.Z_scaled_sq;
    alpha = e.alpha;
    Cvar = e.Cvar;
  }
};

}  // namespace ogpoe
