// Initial inducing inputs for an update: greedy pivoted Cholesky over the candidates (the old
// inducing inputs Z_a, then the new batch). Each step takes the candidate with the largest
// residual prior variance k(x,x) - Q(x,x) given the points already taken, so the start covers the
// old region and whatever part of the new batch Z_a does not explain. Deterministic and O(M nc
// (D+M)). See docs/math.md, section "Initial inducing inputs", for why this rule.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "ogpoe/se_ard_kernel.hpp"

namespace ogpoe {

template <int D, int M, int MaxCandidates>
class InducingSelector {
 public:
  using Candidates = Eigen::Matrix<double, D, MaxCandidates>;

  /// Picks M columns of `candidates` (the first `count` are valid) into Z. When fewer than M
  /// candidates carry residual variance (count < M, or duplicates), the remaining inducing inputs
  /// are copies of the taken ones shifted by a tenth of a lengthscale along successive axes, so
  /// K_uu stays well conditioned.
  void select(const SeArdKernel<D>& kernel, const Candidates& candidates, int count,
              Eigen::Matrix<double, D, M>& Z) noexcept {
    const double sf2 = kernel.signal_variance();
    residual_.setConstant(sf2);
    taken_.setZero();
    int picked = 0;
    for (; picked < M; ++picked) {
      int best = -1;
      double best_var = 1e-10 * sf2;
      for (int i = 0; i < count; ++i) {
        if (taken_(i) == 0 && residual_(i) > best_var) {
          best = i;
          best_var = residual_(i);
        }
      }
      if (best < 0) break;
      taken_(best) = 1;
      Z.col(picked) = candidates.col(best);
      const double inv_pivot = 1.0 / std::sqrt(best_var);
      auto L = Eigen::Map<Eigen::Matrix<double, M, MaxCandidates>, Eigen::Aligned16>(factor_);
      for (int i = 0; i < count; ++i) {
        double v = kernel(candidates.col(best), candidates.col(i));
        for (int j = 0; j < picked; ++j) v -= L(j, best) * L(j, i);
        L(picked, i) = v * inv_pivot;
        residual_(i) -= L(picked, i) * L(picked, i);
      }
    }
    const Eigen::Matrix<double, D, 1> ell = kernel.log_ell.array().exp().matrix();
    for (int k = picked; k < M; ++k) {
      const int src = picked > 0 ? k % picked : 0;
      Z.col(k) = picked > 0 ? Eigen::Matrix<double, D, 1>(Z.col(src))
                            : Eigen::Matrix<double, D, 1>(candidates.col(0));
      const int axis = k % D;
      Z(axis, k) += 0.1 * ell(axis) * static_cast<double>(1 + k / D);
    }
  }

 private:
  // The partial Cholesky factor L (M x MaxCandidates, column-major) as a plain array: at M = 70
  // and 270 candidates it is 151 KB, above the size Eigen accepts for a fixed-size object.
  alignas(16) double factor_[static_cast<std::size_t>(M) * static_cast<std::size_t>(MaxCandidates)];
  Eigen::Matrix<double, MaxCandidates, 1> residual_;
  Eigen::Matrix<int, MaxCandidates, 1> taken_;
};

}  // namespace ogpoe
