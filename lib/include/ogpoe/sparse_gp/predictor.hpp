// The prediction cache of an expert and the O(M D + M^2) prediction from it (docs/math.md P1-P3).
// GpPredictor is the part of an expert that a real-time reader needs: a model snapshot is an
// array of these (runtime hand-off), so it is trivially copyable and holds no pointers.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "ogpoe/register_gemv.hpp"
#include "ogpoe/se_ard_kernel.hpp"
#include "ogpoe/sparse_gp/types.hpp"

namespace ogpoe {
namespace detail {

/// mean = alpha' k(Z, x), V = sf2 - k' Cvar k (P1-P3). The cache is plain column-major arrays:
/// Zt_scaled = (diag(1/l) Z)' (M x D, one column per input dimension, so that k = Zt x_s is a
/// register-held product, register_gemv.hpp), Z_scaled_sq the |z_j|^2 (M), alpha (M x R),
/// Cvar (M x M).
template <int D, int M, int R, class DX>
GpPrediction<R> predict_from_cache(double log_sf2, double sf2, double sn2,
                                   const double* inverse_lengthscale, const double* Zt_scaled,
                                   const double* Z_scaled_sq, const double* alpha,
                                   const double* Cvar, const Eigen::MatrixBase<DX>& x) noexcept {
  GpPrediction<R> out;
  out.prior_variance = sf2;
  out.noise_variance = sn2;
  const Eigen::Matrix<double, D, 1> xs =
      x.cwiseProduct(Eigen::Map<const Eigen::Matrix<double, D, 1>>(inverse_lengthscale));
  Eigen::Matrix<double, M, 1> k;
  gemv_registers<M, D>(Zt_scaled, xs.data(), k.data());
  // |z|^2 + |x|^2 - 2 z'x can round slightly below zero: clamp. Floored exponent: no subnormal k
  // far from the data (kKernelLogFloor, se_ard_kernel.hpp). The exp runs on a copy padded to a
  // multiple of 8 so that every element goes through the vectorised exp (an M that is not a
  // multiple of the packet size otherwise leaves a scalar std::exp tail).
  constexpr int Mp = (M + 7) / 8 * 8;
  Eigen::Array<double, Mp, 1> e;
  e.template head<M>() =
      log_sf2 - 0.5 * (Eigen::Map<const Eigen::Array<double, M, 1>>(Z_scaled_sq) +
                       xs.squaredNorm() - 2.0 * k.array())
                          .max(0.0);
  if constexpr (Mp > M) e.template tail<Mp - M>().setConstant(kKernelLogFloor);
  e = e.max(kKernelLogFloor).exp();
  k = e.template head<M>().matrix();
  out.mean.noalias() = Eigen::Map<const Eigen::Matrix<double, M, R>>(alpha).transpose() * k;
  // Cvar k goes into e's storage (no longer needed): the RT stack frame stays small.
  gemv_registers<M, M>(Cvar, k.data(), e.data());
  const double reduction = k.dot(e.template head<M>().matrix());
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
  double Zt_scaled[static_cast<std::size_t>(M * D)];  ///< (diag(1/l) Z)', M x D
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
    return detail::predict_from_cache<D, M, R>(log_sf2, signal_variance, noise_variance,
                                               inverse_lengthscale, Zt_scaled, Z_scaled_sq, alpha,
                                               Cvar, x);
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
    Eigen::Map<Eigen::Matrix<double, M, D>>{Zt_scaled} = e.Z_scaled.transpose();
    Eigen::Map<Eigen::Matrix<double, M, 1>>{Z_scaled_sq} = e.Z_scaled_sq;
    Eigen::Map<Eigen::Matrix<double, M, R>>{alpha} = e.alpha;
    Eigen::Map<Eigen::Matrix<double, M, M>>{Cvar} = e.Cvar;
  }
};

}  // namespace ogpoe
