// Products of Eigen operands for the sparse-GP bound: the level-3 kernels (ogpoe/dense/level3.hpp,
// compiled once) for any operand whose extents are not all known at compile time or are large,
// and Eigen's fixed-size expression when every extent is known and small. At small fixed sizes
// GCC specialises the expression and it beats the compiled drivers' per-call setup (through the
// kernels alone the bound ran 13-17 % more instructions at the 1-D toy's M = 10 and 11 % more at
// D = 2, M = 20 than the fixed-size expressions before them); at large sizes the expressions
// cost about a second of compile time each per shape and gain nothing (docs/CONTRIBUTING.md,
// "Build time"). Small: every extent known at compile time <= kInlineExtent (a batch extent may
// be run-time), which takes in the low-dimensional shapes (D, M <= 20) and leaves the robot
// shapes (CTR M = 25, SARCOS M = 50) to the kernels. The operations are the kernels' (same
// preconditions, same results up to rounding).
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "ogpoe/dense/eigen_views.hpp"
#include "ogpoe/dense/level3.hpp"

namespace ogpoe::dense {

inline constexpr int kInlineExtent = 20;

/// An operand the expressions may take: each extent known and <= kInlineExtent, or run-time with
/// a compile-time maximum (a batch block: Eigen then needs no heap either).
template <class T>
constexpr bool inline_sized() noexcept {
  using U = std::decay_t<T>;
  constexpr bool rows = U::RowsAtCompileTime != Eigen::Dynamic
                            ? U::RowsAtCompileTime <= kInlineExtent
                            : U::MaxRowsAtCompileTime != Eigen::Dynamic;
  constexpr bool cols = U::ColsAtCompileTime != Eigen::Dynamic
                            ? U::ColsAtCompileTime <= kInlineExtent
                            : U::MaxColsAtCompileTime != Eigen::Dynamic;
  return rows && cols;
}

/// C = alpha op_a(A) op_b(B) + beta C, beta 0 or 1 (level3.hpp gemm).
template <Op OpA, Op OpB, class A, class B, class C>
bool product(double alpha, const A& a, const B& b, double beta, C&& c,
             const PackBuffers& pack) noexcept {
  if constexpr (inline_sized<A>() && inline_sized<B>() && inline_sized<C>()) {
    if (!(beta == 0.0 || beta == 1.0)) return false;
    const auto op_a = [&a]() -> decltype(auto) {
      if constexpr (OpA == Op::Plain) {
        return (a);
      } else {
        return a.transpose();
      }
    };
    const auto op_b = [&b]() -> decltype(auto) {
      if constexpr (OpB == Op::Plain) {
        return (b);
      } else {
        return b.transpose();
      }
    };
    if (beta == 0.0) {
      c.noalias() = alpha * op_a() * op_b();
    } else {
      c.noalias() += alpha * op_a() * op_b();
    }
    return true;
  } else {
    return gemm(alpha, cview(a), OpA, cview(b), OpB, beta, view(c), pack);
  }
}

/// C = alpha op_l(L) B, L lower triangular (level3.hpp trmm_left_lower).
template <Op OpL, class L, class B, class C>
bool triangular_product(double alpha, const L& l, const B& b, C&& c,
                        const PackBuffers& pack) noexcept {
  if constexpr (inline_sized<L>() && inline_sized<B>() && inline_sized<C>()) {
    if constexpr (OpL == Op::Plain) {
      c.noalias() = l.template triangularView<Eigen::Lower>() * b;
    } else {
      c.noalias() = l.transpose().template triangularView<Eigen::Upper>() * b;
    }
    if (alpha != 1.0) c *= alpha;
    return true;
  } else {
    return trmm_left_lower(alpha, cview(l), OpL, cview(b), view(c), pack);
  }
}

/// C = alpha B L, L lower triangular (level3.hpp trmm_right_lower).
template <class B, class L, class C>
bool triangular_product_right(double alpha, const B& b, const L& l, C&& c,
                              const PackBuffers& pack) noexcept {
  if constexpr (inline_sized<L>() && inline_sized<B>() && inline_sized<C>()) {
    c.noalias() = b * l.template triangularView<Eigen::Lower>();
    if (alpha != 1.0) c *= alpha;
    return true;
  } else {
    return trmm_right_lower(alpha, cview(b), cview(l), view(c), pack);
  }
}

/// B = L^-1 B in place (level3.hpp trsm_left_lower).
template <class L, class B>
bool triangular_solve(const L& l, B&& b, const PackBuffers& pack) noexcept {
  if constexpr (inline_sized<L>() && inline_sized<B>()) {
    l.template triangularView<Eigen::Lower>().solveInPlace(b);
    return true;
  } else {
    return trsm_left_lower(cview(l), view(b), pack);
  }
}

/// lower(C) += alpha A A' (level3.hpp syrk_lower).
template <class A, class C>
bool rank_update(double alpha, const A& a, C&& c, const PackBuffers& pack) noexcept {
  if constexpr (inline_sized<A>() && inline_sized<C>()) {
    c.template selfadjointView<Eigen::Lower>().rankUpdate(a, alpha);
    return true;
  } else {
    return syrk_lower(alpha, cview(a), view(c), pack);
  }
}

}  // namespace ogpoe::dense
