// One OGPoE expert: the state of a streaming sparse variational GP (Bui, Nguyen & Turner 2017)
// and its prediction cache. Fixed size: sizeof(SparseGpExpert<D, M, R>) is its whole memory.
// Training scratch lives in the shared ExpertTrainer (sparse_gp/expert_trainer.hpp), so that K
// experts cost K states plus one workspace.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "ogpoe/sparse_gp/predictor.hpp"
#include "ogpoe/sparse_gp/types.hpp"

namespace ogpoe {

template <int D, int M, int R = 1>
class SparseGpExpert {
 public:
  static_assert(M >= 1 && R >= 1, "capacities must be positive");
  static constexpr int kInputDim = D;
  static constexpr int kInducing = M;
  static constexpr int kOutputs = R;
  using Input = Eigen::Matrix<double, D, 1>;
  using InducingInputs = Eigen::Matrix<double, D, M>;
  using MatMM = Eigen::Matrix<double, M, M>;
  using MatMR = Eigen::Matrix<double, M, R>;
  using Prediction = GpPrediction<R>;

  // --- Posterior q(u) = N(m, S) at the inducing inputs Z, kept in the pseudo-observation form
  // that the next online update needs (docs/math.md eqs. B6-B8):
  GpHyperparameters<D> hyper;  ///< theta after the last update
  InducingInputs Z = InducingInputs::Zero();
  MatMM P = MatMM::Zero();  ///< S^-1 - K_zz^-1: precision of the old data seen through u
  MatMR H = MatMR::Zero();  ///< S^-1 m (one column per output)
  double const_term = 0.0;  ///< -R/2 log|S| + R/2 log|K_zz| - 1/2 sum_r m_r' S^-1 m_r

  // --- Prediction cache (eq. P1-P3): mean = alpha' k(Z, x), V = sf2 - k' Cvar k.
  MatMR alpha = MatMR::Zero();  ///< A^-1 c = K_zz^-1 m
  MatMM Cvar = MatMM::Zero();   ///< K_zz^-1 - A^-1 = K_zz^-1 - K_zz^-1 S K_zz^-1
  InducingInputs Z_scaled = InducingInputs::Zero();  ///< diag(1/l) Z
  Eigen::Matrix<double, M, 1> Z_scaled_sq = Eigen::Matrix<double, M, 1>::Zero();
  Input inverse_lengthscale = Input::Ones();

  MeanFunction<D, R> mean_function;  ///< hybrid mode (not serialised: re-attach after a load)
  bool has_posterior = false;
  std::int64_t samples_seen = 0;
  double last_free_energy = 0.0;

  /// Prediction at x: O(M D + M^2 + M R), no solve, no heap (eqs. P1-P3).
  template <class DX>
  Prediction predict(const Eigen::MatrixBase<DX>& x) const noexcept {
    Prediction out;
    if (has_posterior) {
      // The cache layout the predictor keeps (GpPredictor): Z_s transposed. Off the RT path.
      const Eigen::Matrix<double, M, D> Zt_scaled = Z_scaled.transpose();
      out = detail::predict_from_cache<D, M, R>(
          hyper.kernel.log_sf2, hyper.kernel.signal_variance(), hyper.noise_variance(),
          inverse_lengthscale.data(), Zt_scaled.data(), Z_scaled_sq.data(), alpha.data(),
          Cvar.data(), x);
    } else {
      out.prior_variance = out.latent_variance = hyper.kernel.signal_variance();
      out.noise_variance = hyper.noise_variance();
    }
    if (mean_function.active()) {
      const Eigen::Matrix<double, D, 1> xe = x;
      Eigen::Matrix<double, R, 1> m;
      mean_function.evaluate(xe.data(), m.data());
      out.mean += m;
    }
    return out;
  }

  /// Refreshes Z_scaled, Z_scaled_sq and inverse_lengthscale from hyper and Z.
  void refresh_prediction_geometry() noexcept {
    inverse_lengthscale = (-hyper.kernel.log_ell.array()).exp().matrix();
    Z_scaled = inverse_lengthscale.asDiagonal() * Z;
    Z_scaled_sq = Z_scaled.colwise().squaredNorm().transpose();
  }
};

}  // namespace ogpoe
