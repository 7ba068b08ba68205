// The L-BFGS-B core's interface: the algorithm is compiled once (lib/src/lbfgsb/minimize.cpp, the
// archive ogpoe::lbfgsb) for run-time n and m, over arrays its caller owns. Lbfgsb<N, Memory>
// (ogpoe/lbfgsb.hpp) is the sized front end that holds those arrays; a new size costs a few
// pointer assignments to compile, not the whole solver (docs/CONTRIBUTING.md, "Build time").
#pragma once

#include "ogpoe/lbfgsb/options.hpp"

namespace ogpoe::lbfgsb_detail {

/// Caller-owned arrays for n variables and m correction pairs, column-major, none aliasing
/// another, each starting on a 64-byte boundary. The n-vectors and the 2m-vectors are laid out at
/// strides padded to 8 doubles, so that each starts as aligned as a fixed-size Eigen vector did
/// (no scalar peel before the vectorised loops). The sums still differ from the fixed-size
/// version's in the last digits: Eigen orders fixed-size and run-time-size reductions
/// differently (docs/lbfgsb.md). Their sizes, in doubles unless stated:
struct Workspace {
  int n = 0;
  int m = 0;
  double* ws = nullptr;       ///< n m: S, the steps (ring buffer)
  double* wy = nullptr;       ///< n m: Y, the gradient changes (ring buffer)
  double* square = nullptr;   ///< 6 m m: S'Y, S'S, T's factor, Y'ZZ'Y, S'AA'S, L_a / R_z
  double* wn = nullptr;       ///< 4 m m: the factor of K
  double* small = nullptr;    ///< 6 small_stride(m): six vectors of length 2 m
  double* vectors = nullptr;  ///< 11 vector_stride(n)
  int* ints = nullptr;        ///< 7 n ints
};

constexpr long vector_stride(int n) noexcept {
  return (n + 7L) / 8 * 8;
}
constexpr long small_stride(int m) noexcept {
  return (2L * m + 7) / 8 * 8;
}

/// Computes the objective at x (the array passed to minimize) and writes its gradient to g.
using Evaluate = double (*)(void* context);

/// L-BFGS-B over lower <= x <= upper (ogpoe/lbfgsb.hpp, Lbfgsb::minimize, says what it does).
/// x and g have n entries; evaluate(context) reads x and writes g. Every outcome is a status in
/// the result; InvalidBounds also when the workspace is incomplete.
LbfgsbResult minimize(const Workspace& workspace, Evaluate evaluate, void* context, double* x,
                      double* g, const double* lower, const double* upper,
                      const LbfgsbOptions& options) noexcept;

}  // namespace ogpoe::lbfgsb_detail
