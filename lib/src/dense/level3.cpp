// The level-3 kernels of ogpoe/dense/level3.hpp: Eigen 3.4's own product and solve drivers
// (Eigen::internal, stable within 3.4) called with run-time sizes and a blocking object whose
// packing buffers are the caller's. The blocking is one block per operand (kc = depth,
// mc = rows, nc = cols), exactly what Eigen's fixed-size products use (gemm_blocking_space with
// finite sizes), so the arithmetic and its order are those of the fixed-size expressions.
#include "ogpoe/dense/level3.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <cstring>

namespace ogpoe::dense {
namespace {

using Eigen::ColMajor;
using Eigen::Index;
using Eigen::RowMajor;
namespace ei = Eigen::internal;

/// Hands the caller's buffers to the drivers: they pack into blockA()/blockB() when non-null and
/// only otherwise fall back to alloca/malloc (the fallback cmake/check_no_heap.py accepts).
class CallerBlocking final : public ei::level3_blocking<double, double> {
 public:
  CallerBlocking(const PackBuffers& pack, Index mc, Index nc, Index kc) noexcept {
    this->m_blockA = pack.lhs;
    this->m_blockB = pack.rhs;
    this->m_mc = mc;
    this->m_nc = nc;
    this->m_kc = kc;
  }
};

bool valid(const ConstMatrixView& v) noexcept {
  return v.data != nullptr && v.rows > 0 && v.cols > 0 && v.stride >= v.rows;
}
bool aligned(const double* p) noexcept {
  return reinterpret_cast<std::uintptr_t>(p) % kPackAlignment == 0;
}
bool fits(const PackBuffers& p, std::size_t lhs, std::size_t rhs) noexcept {
  return p.lhs != nullptr && p.rhs != nullptr && aligned(p.lhs) && aligned(p.rhs) &&
         p.lhs_size >= lhs && p.rhs_size >= rhs;
}
bool square(const ConstMatrixView& v) noexcept {
  return v.rows == v.cols;
}
void set_zero(const MatrixView& c) noexcept {
  // A small contiguous output in one fill: at the 1-D toy's sizes the per-column fills cost 4 %
  // of the bound. Larger ones stay column by column, as before: glibc fills more than 2 KiB with
  // `rep stosb`, which callgrind counts per byte, so one fill would move the recorded SARCOS
  // count by 8 % (tests/wcet) without a measured change in time.
  const std::size_t count = static_cast<std::size_t>(c.rows) * static_cast<std::size_t>(c.cols);
  if (c.stride == c.rows && count <= 256) {
    std::memset(c.data, 0, sizeof(double) * count);  // all-zero bytes are +0.0 in IEEE 754
    return;
  }
  for (int j = 0; j < c.cols; ++j)
    for (int i = 0; i < c.rows; ++i) c.data[i + static_cast<std::ptrdiff_t>(j) * c.stride] = 0.0;
}

// An operand's storage order as the drivers see it: A' of a column-major A is row-major with
// the same stride.
template <int LhsOrder, int RhsOrder>
void gemm_run(const MatrixView& c, Index depth, const double* a, Index lda, const double* b,
              Index ldb, double alpha, CallerBlocking& blocking) noexcept {
  ei::general_matrix_matrix_product<Index, double, LhsOrder, false, double, RhsOrder, false,
                                    ColMajor, 1>::run(c.rows, c.cols, depth, a, lda, b, ldb, c.data,
                                                      1, c.stride, alpha, blocking, nullptr);
}

// Matrix-vector products (one output column) and outer products (depth one) take Eigen's
// level-2 kernels or a loop: packing a single column costs more than the product, and these are
// the paths Eigen's fixed-size expressions take for them too.
using ColMapper = ei::const_blas_data_mapper<double, Index, ColMajor>;
using RowMapper = ei::const_blas_data_mapper<double, Index, RowMajor>;

/// c += alpha op_a(A) b for c of `rows` contiguous entries, b `depth` entries `b_incr` apart
/// (contiguous when op_a transposes A). False when the layout does not allow it.
bool gemv(double alpha, const ConstMatrixView& A, bool ta, int rows, int depth, const double* b,
          Index b_incr, double* c) noexcept {
  if (!ta) {
    ei::general_matrix_vector_product<Index, double, ColMapper, ColMajor, false, double, RowMapper,
                                      false>::run(rows, depth, ColMapper(A.data, A.stride),
                                                  RowMapper(b, b_incr), c, 1, alpha);
    return true;
  }
  if (b_incr != 1) return false;
  ei::general_matrix_vector_product<Index, double, RowMapper, RowMajor, false, double, ColMapper,
                                    false>::run(rows, depth, RowMapper(A.data, A.stride),
                                                ColMapper(b, 1), c, 1, alpha);
  return true;
}

/// One output row: C' += alpha op_b(B)' a with a = op_a(A)'s one row (the kernel adjoints at
/// D = 1). False when the layout does not allow it.
bool gemv_row(double alpha, const ConstMatrixView& A, bool ta, const ConstMatrixView& B, bool tb,
              int depth, const MatrixView& C) noexcept {
  const Index a_incr = ta ? 1 : A.stride;
  if (!tb && a_incr == 1) {  // B' read row-major; the result may be strided
    ei::general_matrix_vector_product<Index, double, RowMapper, RowMajor, false, double, ColMapper,
                                      false>::run(C.cols, depth, RowMapper(B.data, B.stride),
                                                  ColMapper(A.data, 1), C.data, C.stride, alpha);
    return true;
  }
  if (tb && C.stride == 1) {
    ei::general_matrix_vector_product<Index, double, ColMapper, ColMajor, false, double, RowMapper,
                                      false>::run(C.cols, depth, ColMapper(B.data, B.stride),
                                                  RowMapper(A.data, a_incr), C.data, 1, alpha);
    return true;
  }
  return false;
}

/// C += alpha a b' with a = op_a(A)'s one column and b = op_b(B)'s one row.
void outer(double alpha, const ConstMatrixView& A, bool ta, const ConstMatrixView& B, bool tb,
           const MatrixView& C) noexcept {
  const std::ptrdiff_t a_incr = ta ? A.stride : 1;
  const std::ptrdiff_t b_incr = tb ? 1 : B.stride;
  for (int j = 0; j < C.cols; ++j) {
    const double bj = alpha * B.data[j * b_incr];
    double* c = C.data + static_cast<std::ptrdiff_t>(j) * C.stride;
    if (a_incr == 1) {
      for (int i = 0; i < C.rows; ++i) c[i] += bj * A.data[i];
    } else {
      for (int i = 0; i < C.rows; ++i) c[i] += bj * A.data[i * a_incr];
    }
  }
}

/// C += alpha T B for the triangle `Mode` of T = L read in storage order `LOrder`.
template <int Mode, int LOrder>
void trmm_left_run(double alpha, const ConstMatrixView& L, const ConstMatrixView& B,
                   const MatrixView& C, CallerBlocking& blocking) noexcept {
  ei::product_triangular_matrix_matrix<double, Index, Mode, true, LOrder, false, ColMajor, false,
                                       ColMajor, 1>::run(L.rows, B.cols, L.rows, L.data, L.stride,
                                                         B.data, B.stride, C.data, 1, C.stride,
                                                         alpha, blocking);
}

}  // namespace

bool gemm(double alpha, ConstMatrixView A, Op op_a, ConstMatrixView B, Op op_b, double beta,
          MatrixView C, const PackBuffers& pack) noexcept {
  if (!valid(A) || !valid(B) || !valid(C) || !(beta == 0.0 || beta == 1.0)) return false;
  const bool ta = op_a == Op::Transposed;
  const bool tb = op_b == Op::Transposed;
  const int rows = ta ? A.cols : A.rows;
  const int depth = ta ? A.rows : A.cols;
  const int cols = tb ? B.rows : B.cols;
  if ((tb ? B.cols : B.rows) != depth || C.rows != rows || C.cols != cols) return false;
  if (!fits(pack, lhs_pack(rows, depth), rhs_pack(depth, cols))) return false;
  if (beta == 0.0) set_zero(C);
  if (depth == 1) {
    outer(alpha, A, ta, B, tb, C);
    return true;
  }
  if (cols == 1 && gemv(alpha, A, ta, rows, depth, B.data, tb ? B.stride : 1, C.data)) return true;
  if (rows == 1 && gemv_row(alpha, A, ta, B, tb, depth, C)) return true;
  CallerBlocking blocking(pack, rows, cols, depth);
  if (!ta && !tb) {
    gemm_run<ColMajor, ColMajor>(C, depth, A.data, A.stride, B.data, B.stride, alpha, blocking);
  } else if (!ta) {
    gemm_run<ColMajor, RowMajor>(C, depth, A.data, A.stride, B.data, B.stride, alpha, blocking);
  } else if (!tb) {
    gemm_run<RowMajor, ColMajor>(C, depth, A.data, A.stride, B.data, B.stride, alpha, blocking);
  } else {
    gemm_run<RowMajor, RowMajor>(C, depth, A.data, A.stride, B.data, B.stride, alpha, blocking);
  }
  return true;
}

bool trmm_left_lower(double alpha, ConstMatrixView L, Op op_l, ConstMatrixView B, MatrixView C,
                     const PackBuffers& pack) noexcept {
  if (!valid(L) || !square(L) || !valid(B) || !valid(C) || B.rows != L.rows || C.rows != B.rows ||
      C.cols != B.cols)
    return false;
  const int n = L.rows;
  if (!fits(pack, lhs_pack(n, n), rhs_pack(n, B.cols))) return false;
  set_zero(C);
  if (B.cols == 1) {  // Eigen's triangular matrix-vector kernel
    if (op_l == Op::Plain) {
      ei::triangular_matrix_vector_product<Index, Eigen::Lower, double, false, double, false,
                                           ColMajor>::run(n, n, L.data, L.stride, B.data, 1, C.data,
                                                          1, alpha);
    } else {
      ei::triangular_matrix_vector_product<Index, Eigen::Upper, double, false, double, false,
                                           RowMajor>::run(n, n, L.data, L.stride, B.data, 1, C.data,
                                                          1, alpha);
    }
    return true;
  }
  CallerBlocking blocking(pack, n, B.cols, n);
  if (op_l == Op::Plain) {
    trmm_left_run<Eigen::Lower, ColMajor>(alpha, L, B, C, blocking);
  } else {  // L' is upper triangular: L read row-major
    trmm_left_run<Eigen::Upper, RowMajor>(alpha, L, B, C, blocking);
  }
  return true;
}

bool trmm_right_lower(double alpha, ConstMatrixView B, ConstMatrixView L, MatrixView C,
                      const PackBuffers& pack) noexcept {
  if (!valid(L) || !square(L) || !valid(B) || !valid(C) || B.cols != L.rows || C.rows != B.rows ||
      C.cols != B.cols)
    return false;
  const int n = L.rows;
  if (!fits(pack, lhs_pack(B.rows, n), rhs_pack(n, n))) return false;
  set_zero(C);
  CallerBlocking blocking(pack, B.rows, n, n);
  ei::product_triangular_matrix_matrix<double, Index, Eigen::Lower, false, ColMajor, false,
                                       ColMajor, false, ColMajor, 1>::run(B.rows, n, n, B.data,
                                                                          B.stride, L.data,
                                                                          L.stride, C.data, 1,
                                                                          C.stride, alpha,
                                                                          blocking);
  return true;
}

bool trsm_left_lower(ConstMatrixView L, MatrixView B, const PackBuffers& pack) noexcept {
  if (!valid(L) || !square(L) || !valid(B) || B.rows != L.rows) return false;
  const int n = L.rows;
  if (!fits(pack, lhs_pack(n, n), rhs_pack(n, B.cols))) return false;
  CallerBlocking blocking(pack, n, B.cols, n);
  ei::triangular_solve_matrix<double, Index, Eigen::OnTheLeft, Eigen::Lower, false, ColMajor,
                              ColMajor, 1>::run(n, B.cols, L.data, L.stride, B.data, 1, B.stride,
                                                blocking);
  return true;
}

bool syrk_lower(double alpha, ConstMatrixView A, MatrixView C, const PackBuffers& pack) noexcept {
  if (!valid(A) || !valid(C) || C.rows != A.rows || C.cols != A.rows) return false;
  const int n = A.rows;
  const int depth = A.cols;
  if (!fits(pack, lhs_pack(n, depth), rhs_pack(depth, n))) return false;
  CallerBlocking blocking(pack, n, n, depth);
  // A A': the rhs is A read row-major.
  ei::general_matrix_matrix_triangular_product<Index, double, ColMajor, false, double, RowMajor,
                                               false, ColMajor, 1, Eigen::Lower>::run(n, depth,
                                                                                      A.data,
                                                                                      A.stride,
                                                                                      A.data,
                                                                                      A.stride,
                                                                                      C.data, 1,
                                                                                      C.stride,
                                                                                      alpha,
                                                                                      blocking);
  return true;
}

}  // namespace ogpoe::dense
