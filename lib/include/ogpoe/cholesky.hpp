// Cholesky factorisation with a bounded jitter escalation. Allocation-free, fixed operation count
// (n^3/3 multiply-adds per attempt, at most JitterPolicy::max_attempts attempts).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "ogpoe/status.hpp"

namespace ogpoe {

/// How much diagonal jitter may be added before a covariance is declared not positive definite.
/// The jitter is relative to the mean of the diagonal, so it is independent of the output scale.
struct JitterPolicy {
  double initial_relative = 1e-8;  ///< first jitter added (times mean diagonal)
  double growth = 10.0;            ///< factor between attempts
  int max_attempts = 5;            ///< attempts after the jitter-free one (1e-8 .. 1e-4)
};

/// In-place lower Cholesky factor of the symmetric matrix A (its lower triangle is read, the
/// strict upper triangle is zeroed). Returns false on a non-positive or non-finite pivot.
template <class Derived>
bool cholesky_in_place(const Eigen::MatrixBase<Derived>& A_inout) noexcept {
  auto& A = const_cast<Eigen::MatrixBase<Derived>&>(A_inout);
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double pivot = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) pivot -= A(j, k) * A(j, k);
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    const double ljj = std::sqrt(pivot);
    A(j, j) = ljj;
    const double inv = 1.0 / ljj;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= A(i, k) * A(j, k);
      A(i, j) = s * inv;
    }
    for (Eigen::Index i = 0; i < j; ++i) A(i, j) = 0.0;
  }
  return true;
}

/// L = chol(A + jitter * I), escalating jitter per `policy`. `jitter_used` receives the absolute
/// jitter that succeeded (0 when none was needed). A is not modified.
template <class DA, class DL>
Status cholesky_with_jitter(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DL>& L_out,
                            const JitterPolicy& policy, double& jitter_used) noexcept {
  auto& L = const_cast<Eigen::MatrixBase<DL>&>(L_out);
  const Eigen::Index n = A.rows();
  const double mean_diag = n > 0 ? A.diagonal().sum() / static_cast<double>(n) : 1.0;
  if (!std::isfinite(mean_diag)) return Status::NonFiniteInput;
  double jitter = 0.0;
  for (int attempt = 0; attempt <= policy.max_attempts; ++attempt) {
    L = A;
    L.diagonal().array() += jitter;
    if (cholesky_in_place(L)) {
      jitter_used = jitter;
      return Status::Ok;
    }
    jitter =
        (attempt == 0) ? policy.initial_relative * std::fabs(mean_diag) : jitter * policy.growth;
  }
  return Status::CholeskyFailed;
}

}  // namespace ogpoe
