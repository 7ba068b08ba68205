// The prediction cache of an expert and the O(M D + M^2) prediction from it (docs/math.md P1-P3).
// GpPredictor is the part of an expert that a real-time reader needs: a model snapshot is an
// array of these (runtime hand-off), so it is trivially copyable and holds no pointers.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "ogpoe/sparse_gp/types.hpp"

namespace ogpoe {
namespace detail {

/// mean = alpha' k(Z, x), V = sf2 - k' Cvar k, with Z stored pre-scaled by 1/l (P1-P3).
template <int D, int M, int R, class TL, class TZ, class TZ2, class TA, class TC, class DX>
GpPrediction<R> predict_from_cache(double log_sf2, double sf2, double sn2,
                                   const TL& inverse_lengthscale, const TZ& Z_scaled,
                                   const TZ2& Z_scaled_sq, const TA& alpha, const TC& Cvar,
                                   const Eigen::MatrixBase<DX>& x) noexcept {
  GpPrediction<R> out;
  out.prior_variance = sf2;
  out.noise_variance = sn2;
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

/// Plain arrays (column-major, viewed through Eigen::Map): trivially copyable, so a snapshot of
/// many predictors can be handed between threads and processes as bytes.
template <int D, int M, int R>
struct GpPredictor {
  double log_sf2;
  double log_sn2;
  double signal_variance;  ///< exp(log_sf2), cached: two scalar exp per call are ~10 % of predict
  double noise_variance;   ///< exp(log_sn2)
  bool has_posterior;
  double inverse_lengthscale[static_cast<std::size_t>(D)];
  double Z_scaled[static_cast<std::size_t>(D * M)];
  double Z_scaled_sq[static_cast<std::size_t>(M)];
  double alpha[static_cast<std::size_t>(M * R)];
  double Cvar[static_cast<std::size_t>(M * M)];

  /// Latent prediction at a (scaled) input; without a posterior, the prior.
  template <class DX>
  GpPrediction<R> predict(const Eigen::MatrixBase<DX>& x) const noexcept {
    if (!has_posterior) {
      GpPrediction<R> prior;
      prior.prior_variance = prior.latent_variance = signal_variance;
      prior.noise_variance = noise_variance;
      return prior;
    }
    return detail::predict_from_cache<D, M, R>(
        log_sf2, signal_variance, noise_variance,
        Eigen::Map<const Eigen::Matrix<double, D, 1>>(inverse_lengthscale),
        Eigen::Map<const Eigen::Matrix<double, D, M>>(Z_scaled),
        Eigen::Map<const Eigen::Matrix<double, M, 1>>(Z_scaled_sq),
        Eigen::Map<const Eigen::Matrix<double, M, R>>(alpha),
        Eigen::Map<const Eigen::Matrix<double, M, M>>(Cvar), x);
  }

  /// Copies the cache of an expert (SparseGpExpert<D, M, R>).
  template <class Expert>
  void load(const Expert& e) noexcept {
    log_sf2 = e.hyper.kernel.log_sf2;
    log_sn2 = e.hyper.log_sn2;
    signal_variance = std::exp(log_sf2);
    noise_variance = std::exp(log_sn2);
    has_posterior = e.has_posterior;
    Eigen::Map<Eigen::Matrix<double, D, 1>>{inverse_lengthscale} = e.inverse_lengthscale;
    Eigen::Map<Eigen::Matrix<double, D, M>>{Z_scaled} = e.Z_scaled;
    Eigen::Map<Eigen::Matrix<double, M, 1>>{Z_scaled_sq} = e.Z_scaled_sq;
    Eigen::Map<Eigen::Matrix<double, M, R>>{alpha} = e.alpha;
    Eigen::Map<Eigen::Matrix<double, M, M>>{Cvar} = e.Cvar;
  }
};

}  // namespace ogpoe
