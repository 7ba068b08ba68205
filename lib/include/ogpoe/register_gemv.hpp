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
// GCC/Clang vector extensions, not intrinsics: the same code builds for SSE2, AVX2 and NEON, at
// the target's register width (kGemvLanes). A scalar target (Cortex-M7) and other compilers get
// Eigen's product.
// The order of the additions is fixed (column by column), so the result is deterministic; it may
// differ from Eigen's product by rounding only.
#pragma once

#include <Eigen/Core>
#include <cstring>

namespace ogpoe {

/// Doubles per vector register of the target: the accumulators are vectors of this width. A
/// vector wider than the target's registers is split by the compiler, and on targets without a
/// native mode of that width (aarch64: 128-bit NEON) GCC keeps arrays of such vectors in stack
/// memory, which bloats the RT stack frame (measured with -fstack-usage: predict_from_cache
/// 2,944 B on aarch64 with 4-wide vectors, 1,552 B with 2-wide; docs/wcet.md, aarch64).
#if defined(__AVX__)
inline constexpr int kGemvLanes = 4;
#elif defined(__SSE2__) || defined(__aarch64__)
inline constexpr int kGemvLanes = 2;
#else
inline constexpr int kGemvLanes = 1;  // no double-precision vector unit (e.g. Cortex-M7)
#endif

template <int Rows, int Cols>
inline void gemv_registers(const double* A, const double* x, double* y) noexcept {
  static_assert(Rows >= 1 && Cols >= 1, "sizes must be positive");
#if defined(__GNUC__) || defined(__clang__)
  if constexpr (kGemvLanes > 1) {
    constexpr int L = kGemvLanes;
    using Vec = double __attribute__((vector_size(8 * L)));
    constexpr int kFull = Rows / L;
    constexpr int kTail = Rows - L * kFull;
    constexpr int kVectors = kFull + (kTail > 0 ? 1 : 0);
    Vec acc[static_cast<std::size_t>(kVectors)];
    for (int p = 0; p < kVectors; ++p) acc[p] = Vec{};
    for (int j = 0; j < Cols; ++j) {
      Vec b;
      for (int r = 0; r < L; ++r) b[r] = x[j];  // broadcast
      const double* col = A + j * Rows;
#pragma GCC unroll 64
      for (int p = 0; p < kFull; ++p) {
        Vec a;
        std::memcpy(&a, col + L * p, sizeof a);  // an unaligned vector load
        acc[p] += a * b;
      }
      if constexpr (kTail > 0) {
        Vec a = Vec{};
        for (int r = 0; r < kTail; ++r) a[r] = col[L * kFull + r];
        acc[kFull] += a * b;
      }
    }
    for (int p = 0; p < kFull; ++p) std::memcpy(y + L * p, &acc[p], sizeof acc[p]);
    if constexpr (kTail > 0)
      for (int r = 0; r < kTail; ++r) y[L * kFull + r] = acc[kFull][r];
    return;
  }
#endif
  // No vector unit (or another compiler): Eigen's product, which the compiler schedules for
  // the target's scalar FPU.
  Eigen::Map<Eigen::Matrix<double, Rows, 1> >{y}.noalias() =
      Eigen::Map<const Eigen::Matrix<double, Rows, Cols> >{A} *
      Eigen::Map<const Eigen::Matrix<double, Cols, 1> >{x};
}

}  // namespace ogpoe
