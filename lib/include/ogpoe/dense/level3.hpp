// Level-3 dense kernels compiled once (lib/src/level3.cpp) for every model shape: general,
// triangular and symmetric rank-k products and the triangular solve, on column-major views of
// caller storage. Eigen's fixed-size product expressions cost GCC about a second each per shape
// and the bound has some forty (docs/CONTRIBUTING.md, "Build time"); these take run-time sizes
// and reach the same Eigen drivers and micro-kernels, so each shape compiles only the calls.
//
// No heap: Eigen's drivers pack their operands into buffers the caller provides (PackBuffers),
// sized with the *_pack helpers below. A dynamic-size Eigen product would allocate them instead.
#pragma once

#include <cstddef>

namespace ogpoe::dense {

/// A column-major matrix in caller storage: element (i, j) at data[i + j * stride].
struct MatrixView {
  double* data;
  int rows;
  int cols;
  int stride;  ///< >= rows
};

/// The same, read only. A MatrixView converts to it.
struct ConstMatrixView {
  const double* data;
  int rows;
  int cols;
  int stride;
  ConstMatrixView(const double* d, int r, int c, int s) noexcept
      : data(d), rows(r), cols(c), stride(s) {}
  ConstMatrixView(const MatrixView& v) noexcept  // NOLINT(google-explicit-constructor)
      : data(v.data), rows(v.rows), cols(v.cols), stride(v.stride) {}
};

/// An operand as stored or transposed.
enum class Op { Plain, Transposed };

/// Caller-owned packing buffers of the drivers, aligned to kPackAlignment bytes. One pair serves
/// every call in turn (the kernels are not reentrant on the same buffers).
struct PackBuffers {
  double* lhs;
  std::size_t lhs_size;  ///< doubles
  double* rhs;
  std::size_t rhs_size;  ///< doubles
};
inline constexpr std::size_t kPackAlignment = 64;
/// Slack the drivers may use beyond depth x rows (triangular products align one panel).
inline constexpr std::size_t kPackSlack = 16;

/// Buffer sizes (doubles) a product of a rows x depth lhs and a depth x cols rhs needs; a
/// triangular solve of size n with k right-hand sides needs lhs_pack(n, n), rhs_pack(n, k).
constexpr std::size_t lhs_pack(int rows, int depth) noexcept {
  return static_cast<std::size_t>(rows) * static_cast<std::size_t>(depth) + kPackSlack;
}
constexpr std::size_t rhs_pack(int depth, int cols) noexcept {
  return static_cast<std::size_t>(depth) * static_cast<std::size_t>(cols) + kPackSlack;
}

// Every kernel returns false, and leaves its output untouched, when the shapes do not match,
// an extent is not positive, a stride is smaller than the rows, or the buffers are too small or
// misaligned. Outputs must not overlap inputs.

/// C = alpha op_a(A) op_b(B) + beta C, beta 0 (C's old values are not read) or 1.
bool gemm(double alpha, ConstMatrixView A, Op op_a, ConstMatrixView B, Op op_b, double beta,
          MatrixView C, const PackBuffers& pack) noexcept;

/// C = alpha op_l(L) B with L square lower triangular (its strict upper part is not read).
bool trmm_left_lower(double alpha, ConstMatrixView L, Op op_l, ConstMatrixView B, MatrixView C,
                     const PackBuffers& pack) noexcept;

/// C = alpha B L with L square lower triangular (its strict upper part is not read).
bool trmm_right_lower(double alpha, ConstMatrixView B, ConstMatrixView L, MatrixView C,
                      const PackBuffers& pack) noexcept;

/// B = L^-1 B in place, L square lower triangular with a non-zero diagonal.
bool trsm_left_lower(ConstMatrixView L, MatrixView B, const PackBuffers& pack) noexcept;

/// The lower triangle of C (square) += alpha A A'; the strict upper triangle is not touched.
bool syrk_lower(double alpha, ConstMatrixView A, MatrixView C, const PackBuffers& pack) noexcept;

}  // namespace ogpoe::dense
