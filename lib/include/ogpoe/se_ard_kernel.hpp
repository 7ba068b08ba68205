// Squared-exponential kernel with automatic relevance determination (SE-ARD), eq. (1) of the
// OGPoE paper:  k(x, x') = sf2 * exp(-1/2 * sum_d (x_d - x'_d)^2 / l_d^2).
// Parameters are stored as logarithms (log sf2, log l_d) so that optimisation is unconstrained in
// sign; the adjoint helpers below give the gradient of a scalar L with respect to them and to the
// inputs, given G = dL/dK (docs/math.md, section "Kernel adjoints", eqs. K1-K5).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "ogpoe/dense/products.hpp"

namespace ogpoe {

/// Kernel exponents log sf2 - r^2/2 are floored here before exp. Far from the data they would
/// otherwise reach exp(-708) and below: subnormal kernel values, and every multiply-add on a
/// subnormal operand costs x86 cores a microcode assist (docs/wcet.md 1.1: predict 0.57 -> 0.88 us
/// per expert once the query is far from an expert's inducing points) — a data-dependent slowdown
/// that a WCET figure must not have. exp(-200) = 1.4e-87 is absolute: far below the rounding of
/// any sum it enters next to a signal variance within the fit bounds (>= 1e-2 by default), and
/// products of two such values (1.9e-174) stay normal.
inline constexpr double kKernelLogFloor = -200.0;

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
    return std::exp(std::fmax(log_sf2 - 0.5 * r2, kKernelLogFloor));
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
    K = (log_sf2 - 0.5 * K.array()).max(kKernelLogFloor).exp().matrix();
  }

  /// Adjoint of K = cross(A, B) given G = dL/dK (na x nb) and K itself. Adds to the gradients
  /// with respect to log sf2 (eq. K1), log l (K2), the columns of A (K3, when grad_A is non-null)
  /// and of B (K4, when grad_B is non-null). With W = G o K, rs/cs its row/column sums:
  ///   K1  dL/dlog sf2   = sum_ij W_ij
  ///   K2  dL/dlog l_d   = w_d (sum_i a_di^2 rs_i + sum_j b_dj^2 cs_j - 2 a_d W b_d^T)
  ///   K3  dL/da_di      = -w_d (a_di rs_i - (B W^T)_di)
  ///   K4  dL/db_dj      =  w_d ((A W)_dj - b_dj cs_j),          w_d = 1 / l_d^2.
  /// The cross term of K2 is a_d . (B W^T)_d = (A W)_d . b_d, so one D x na x nb product serves
  /// K2 and whichever of K3/K4 is asked for; both take two. Arguments may be fixed-size or blocks
  /// of fixed-size storage (the temporaries then have a fixed maximum size: no heap). The products
  /// go through the level-3 kernels with the caller's packing buffers, which must hold
  /// lhs_pack(D, max(na, nb)) and rhs_pack(max(na, nb), max(na, nb)); false when they do not.
  template <class DA, class DB, class DK, class DG, class DGA, class DGB>
  bool cross_adjoint(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DG>& G,
                     double& grad_log_sf2, Vector& grad_log_ell, Eigen::MatrixBase<DGA>* grad_A,
                     Eigen::MatrixBase<DGB>* grad_B,
                     const dense::PackBuffers& pack) const noexcept {
    constexpr dense::Op kN = dense::Op::Plain;
    constexpr int RK = DK::RowsAtCompileTime, CK = DK::ColsAtCompileTime;
    constexpr int MRK = DK::MaxRowsAtCompileTime, MCK = DK::MaxColsAtCompileTime;
    const Mat<RK, CK, MRK, MCK> W = G.cwiseProduct(K);
    const Mat<RK, 1, MRK, 1> rs = W.rowwise().sum();
    const Mat<1, CK, 1, MCK> cs = W.colwise().sum();
    grad_log_sf2 += rs.sum();
    const Vector w = inverse_squared_lengthscales();
    Vector quad;
    for (int d = 0; d < D; ++d)
      quad(d) = A.row(d).array().square().matrix().dot(rs.transpose()) +
                B.row(d).array().square().matrix().dot(cs);
    bool ok = true;
    if (grad_A != nullptr || grad_B == nullptr) {
      Mat<D, RK, D, MRK> BWt;
      BWt.resize(D, W.rows());
      ok &= dense::product<kN, dense::Op::Transposed>(1.0, B, W, 0.0, BWt, pack);
      for (int d = 0; d < D; ++d) quad(d) -= 2.0 * A.row(d).dot(BWt.row(d));
      if (grad_A != nullptr)
        for (int d = 0; d < D; ++d)
          grad_A->row(d) -= w(d) * (A.row(d).cwiseProduct(rs.transpose()) - BWt.row(d));
      if (grad_B != nullptr) {
        Mat<D, CK, D, MCK> AW;
        AW.resize(D, W.cols());
        ok &= dense::product<kN, kN>(1.0, A, W, 0.0, AW, pack);
        for (int d = 0; d < D; ++d)
          grad_B->row(d) += w(d) * (AW.row(d) - B.row(d).cwiseProduct(cs));
      }
    } else {
      Mat<D, CK, D, MCK> AW;
      AW.resize(D, W.cols());
      ok &= dense::product<kN, kN>(1.0, A, W, 0.0, AW, pack);
      for (int d = 0; d < D; ++d) {
        quad(d) -= 2.0 * AW.row(d).dot(B.row(d));
        grad_B->row(d) += w(d) * (AW.row(d) - B.row(d).cwiseProduct(cs));
      }
    }
    grad_log_ell += w.cwiseProduct(quad);
    return ok;
  }

  /// Adjoint of K = cross(A, A) (both arguments the same points, e.g. K_bb = k(Z, Z)): K3 and K4
  /// summed, with S = W + W' and s = rs + cs' its row sums (docs/math.md K5):
  ///   dL/dlog sf2 = sum_ij W_ij,   dL/dlog l_d = w_d (sum_i a_di^2 s_i - (A S)_d . a_d),
  ///   dL/da_di    = w_d ((A S)_di - a_di s_i).
  /// One D x na x na product instead of the four of two cross_adjoint calls; exact for any G
  /// (symmetry of G is not assumed). The product goes through the level-3 kernels as in
  /// cross_adjoint (buffers of lhs_pack(D, na), rhs_pack(na, na)).
  template <class DA, class DK, class DG, class DGA>
  bool self_adjoint(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DK>& K,
                    const Eigen::MatrixBase<DG>& G, double& grad_log_sf2, Vector& grad_log_ell,
                    Eigen::MatrixBase<DGA>* grad_A, const dense::PackBuffers& pack) const noexcept {
    constexpr int RK = DK::RowsAtCompileTime, MRK = DK::MaxRowsAtCompileTime;
    Mat<RK, RK, MRK, MRK> S = G.cwiseProduct(K);
    grad_log_sf2 += S.sum();
    S += S.transpose().eval();
    const Mat<RK, 1, MRK, 1> s = S.rowwise().sum();
    Mat<D, RK, D, MRK> AS;
    AS.resize(D, S.rows());
    const bool ok = dense::product<dense::Op::Plain, dense::Op::Plain>(1.0, A, S, 0.0, AS, pack);
    const Vector w = inverse_squared_lengthscales();
    for (int d = 0; d < D; ++d) {
      const double quad =
          A.row(d).array().square().matrix().dot(s.transpose()) - AS.row(d).dot(A.row(d));
      grad_log_ell(d) += w(d) * quad;
    }
    if (grad_A != nullptr)
      for (int d = 0; d < D; ++d)
        grad_A->row(d) += w(d) * (AS.row(d) - A.row(d).cwiseProduct(s.transpose()));
    return ok;
  }

 private:
  /// A matrix of (possibly dynamic) size with a fixed maximum: stored inline, never on the heap.
  template <int Rows, int Cols, int MaxRows, int MaxCols>
  using Mat = Eigen::Matrix<double, Rows, Cols,
                            ((MaxRows == 1 && MaxCols != 1) ? Eigen::RowMajor : Eigen::ColMajor),
                            MaxRows, MaxCols>;
};

}  // namespace ogpoe
