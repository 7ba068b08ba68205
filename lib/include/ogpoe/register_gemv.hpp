// y = A x for a small fixed-size column-major A (Rows x Cols), with y held in registers for the
// whole product. This is the kernel of predict()'s two products, k = Z_s' x_s (M x D) and
// Cvar k (M x M) (docs/wcet.md 1.1). Eigen's general matrix-vector kernel re-loads and re-stores
// its partial result for every few columns; at M <= ~60 the whole result fits in the vector
// register file (M = 50: 13 four-wide accumulators), so each column costs one broadcast and
// ceil(Rows / 4) multiply-adds with a memory operand. Measured on the project machine with a
// standalone microbenchmark (2026-12-15, -O3 -march=x86-64-v3, 16 matrices in turn): 50 x 50 in
// 155 ns instead of 228 ns, 50 x 21 in 74 ns instead of 103 ns; in the WCET harness predict went
// from 0.55 to 0.48 us per expert (docs/wcet.md 2.3).
//
// GCC/Clang vector extensions, not intrinsics: the same code builds for SSE2, AVX2, NEON and a
// scalar Cortex-M7 (where the compiler splits the vectors). Other compilers get Eigen's product.
// The order of the additions is fixed (column by column), so the result is deterministic; it may
// differ from Eigen's product by rounding only.
#pragma once

#include <Eigen/Core>
#include <cstring>

namespace ogpoe {

template <int Rows, int Cols>
inline void gemv_registers(const double* A, const double* x, double* y) noexcept {
  static_assert(Rows >= 1 && Cols >= 1, "sizes must be positive");
#if defined(__GNUC__) || defined(__clang__)
  using Vec4 = double __attribute__((vector_size(32)));
  constexpr int kFull = Rows / 4;
  constexpr int kTail = Rows - 4 * kFull;
  constexpr int kVectors = kFull + (kTail > 0 ? 1 : 0);
  Vec4 acc[kVectors];
  for (int p = 0; p < kVectors; ++p) acc[p] = Vec4{0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < Cols; ++j) {
    const Vec4 b = Vec4{x[j], x[j], x[j], x[j]};
    const double* col = A + j * Rows;
#pragma GCC unroll 64
    for (int p = 0; p < kFull; ++p) {
      Vec4 a;
      std::memcpy(&a, col + 4 * p, sizeof a);  // an unaligned vector load
      acc[p] += a * b;
    }
    if constexpr (kTail > 0) {
      Vec4 a = Vec4{0.0, 0.0, 0.0, 0.0};
      for (int r = 0; r < kTail; ++r) a[r] = col[4 * kFull + r];
      acc[kFull] += a * b;
    }
  }
  for (int p = 0; p < kFull; ++p) std::memcpy(y + 4 * p, &acc[p], sizeof acc[p]);
  if constexpr (kTail > 0)
    for (int r = 0; r < kTail; ++r) y[4 * kFull + r] = acc[kFull][r];
#else
  Eigen::Map<Eigen::Matrix<double, Rows, 1> >{y}.noalias() =
      Eigen::Map<const Eigen::Matrix<double, Rows, Cols> >{A} *
      Eigen::Map<const Eigen::Matrix<double, Cols, 1> >{x};
#endif
}

}  // namespace ogpoe
