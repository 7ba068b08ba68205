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
  /// with respect to log sf2, log l (eqs. K1, K2), the columns of A (K3, when grad_A is non-null)
  /// and the columns of B (K4, when grad_B is non-null). `W` is caller-provided scratch (na x nb)
  /// so that no temporary is created.
  template <class DA, class DB, class DK, class DG, class DW, class DGA, class DGB>
  void cross_adjoint(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DG>& G,
                     const Eigen::MatrixBase<DW>& W_scratch, double& grad_log_sf2,
                     Vector& grad_log_ell, Eigen::MatrixBase<DGA>* grad_A,
                     Eigen::MatrixBase<DGB>* grad_B) const noexcept {
    auto& W = const_cast<Eigen::MatrixBase<DW>&>(W_scratch);
    W = G.cwiseProduct(K);  // W_ij = G_ij K_ij; dk/dlog sf2 = k  (K1)
    grad_log_sf2 += W.sum();
    const Vector w = inverse_squared_lengthscales();
    for (int d = 0; d < D; ++d) {
      double acc = 0.0;  // sum_ij W_ij (a_di - b_dj)^2 w_d  (K2)
      for (Eigen::Index j = 0; j < B.cols(); ++j) {
        double col_acc = 0.0;
        double col_lin = 0.0;
        for (Eigen::Index i = 0; i < A.cols(); ++i) {
          const double diff = A(d, i) - B(d, j);
          col_acc += W(i, j) * diff * diff;
          col_lin += W(i, j) * diff;
        }
        acc += col_acc;
        if (grad_B != nullptr) (*grad_B)(d, j) += w(d) * col_lin;  // dk/db = k (a-b) w  (K4)
      }
      grad_log_ell(d) += acc * w(d);
      if (grad_A != nullptr) {
        for (Eigen::Index i = 0; i < A.cols(); ++i) {
          double row_lin = 0.0;
          for (Eigen::Index j = 0; j < B.cols(); ++j) row_lin += W(i, j) * (A(d, i) - B(d, j));
          (*grad_A)(d, i) -= w(d) * row_lin;  // dk/da = -k (a-b) w  (K3)
        }
      }
    }
  }
};

}  // namespace ogpoe
