// Squared-exponential kernel with automatic relevance determination (SE-ARD), eq. (1) of the
// OGPoE paper:  k(x, x') = sf2 * exp(-1/2 * sum_d (x_d - x'_d)^2 / l_d^2).
// Parameters are stored as logarithms (log sf2, log l_d) so that optimisation is unconstrained in
// sign; the adjoint helpers below give the gradient of a scalar L with respect to them and to the
// inputs, given G = dL/dK (docs/math.md, section "Kernel adjoints", eqs. K1-K5).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace ogpoe {

template <int D>
struct SeArdKernel {
  static_assert(D >= 1, "input dimension must be positive");
  using Vector = Eigen::Matrix<double, D, 1>;

  double log_sf2 = 0.0;             ///< log signal variance [log(output unit^2)]
  Vector log_ell = Vector::Zero();  ///< log lengthscales [log(input unit)]

  double signal_variance() const noexcept { return std::exp(log_sf2); }
  Vector inverse_squared_lengthscales() const noexcept {
    return (-2.0 * log_ell.array()).exp().matrix();
  }

  /// k(a, b) for two points.
  template <class DA, class DB>
  double operator()(const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b) const noexcept {
    const Vector w = inverse_squared_lengthscales();
    const double r2 = ((a - b).array().square() * w.array()).sum();
    return std::exp(log_sf2 - 0.5 * r2);
  }

  /// K(i, j) = k(A.col(i), B.col(j)) for all columns of A (D x na) and B (D x nb); K is na x nb.
  /// Uses the exact difference form (no |a|^2+|b|^2-2a'b cancellation): kernel values near the
  /// diagonal decide the conditioning of every Cholesky factor downstream.
  template <class DA, class DB, class DK>
  void cross(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
             const Eigen::MatrixBase<DK>& K_out) const noexcept {
    auto& K = const_cast<Eigen::MatrixBase<DK>&>(K_out);
    const Vector w = inverse_squared_lengthscales();
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      for (Eigen::Index i = 0; i < A.cols(); ++i) {
        double r2 = 0.0;
        for (int d = 0; d < D; ++d) {
          const double diff = A(d, i) - B(d, j);
          r2 += diff * diff * w(d);
        }
        K(i, j) = r2;
      }
    }
    K = (log_sf2 - 0.5 * K.array()).exp().matrix();
  }

  /// Adjoint of K = cross(A, B) given G = dL/dK (na x nb) and K itself. Adds to the gradients
  /// with respect to log sf2 (eq. K1), log l (K2), the columns of A (K3, when grad_A is non-null)
  /// and of B (K4, when grad_B is non-null). With W = G o K, rs/cs its row/column sums:
  ///   K1  dL/dlog sf2   = sum_ij W_ij
  ///   K2  dL/dlog l_d   = w_d (sum_i a_di^2 rs_i + sum_j b_dj^2 cs_j - 2 a_d W b_d^T)
  ///   K3  dL/da_di      = -w_d (a_di rs_i - (B W^T)_di)
  ///   K4  dL/db_dj      =  w_d ((A W)_dj - b_dj cs_j),          w_d = 1 / l_d^2.
  /// Cost: two D x na x nb products plus O(D (na + nb)). Arguments must be fixed-size so that the
  /// temporaries are fixed-size (no heap); padded columns must have G = 0.
  template <class DA, class DB, class DK, class DG, class DGA, class DGB>
  void cross_adjoint(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DG>& G,
                     double& grad_log_sf2, Vector& grad_log_ell, Eigen::MatrixBase<DGA>* grad_A,
                     Eigen::MatrixBase<DGB>* grad_B) const noexcept {
    using WType = Eigen::Matrix<double, DK::RowsAtCompileTime, DK::ColsAtCompileTime>;
    const WType W = G.cwiseProduct(K);
    const Eigen::Matrix<double, DK::RowsAtCompileTime, 1> rs = W.rowwise().sum();
    const Eigen::Matrix<double, 1, DK::ColsAtCompileTime> cs = W.colwise().sum();
    grad_log_sf2 += rs.sum();
    const Vector w = inverse_squared_lengthscales();
    const Eigen::Matrix<double, D, DK::ColsAtCompileTime> AW = A.derived() * W;
    for (int d = 0; d < D; ++d) {
      const double quad = A.row(d).array().square().matrix().dot(rs.transpose()) +
                          B.row(d).array().square().matrix().dot(cs) -
                          2.0 * AW.row(d).dot(B.row(d));
      grad_log_ell(d) += w(d) * quad;
    }
    if (grad_B != nullptr) {
      for (int d = 0; d < D; ++d) grad_B->row(d) += w(d) * (AW.row(d) - B.row(d).cwiseProduct(cs));
    }
    if (grad_A != nullptr) {
      const Eigen::Matrix<double, D, DK::RowsAtCompileTime> BWt = B.derived() * W.transpose();
      for (int d = 0; d < D; ++d)
        grad_A->row(d) -= w(d) * (A.row(d).cwiseProduct(rs.transpose()) - BWt.row(d));
    }
  }
};

}  // namespace ogpoe
