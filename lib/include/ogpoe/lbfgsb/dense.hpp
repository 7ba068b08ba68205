// Small dense kernels on the upper-left n x n corner of fixed-capacity matrices (n <= capacity is
// only known at run time). They mirror LINPACK dpofa/dtrsl, which the reference L-BFGS-B code
// uses, and report failure instead of dividing by a zero pivot.
#pragma once

#include <cmath>

namespace ogpoe::lbfgsb_detail {

/// In-place upper Cholesky factor A = R'R of the leading n x n block starting at (off, off);
/// only the upper triangle is read and written. False on a non-positive pivot.
template <class Mat>
bool cholesky_upper(Mat& a, int off, int n) noexcept {
  for (int j = 0; j < n; ++j) {
    double s = 0.0;
    for (int k = 0; k < j; ++k) {
      double t = a(off + k, off + j);
      for (int i = 0; i < k; ++i) t -= a(off + i, off + k) * a(off + i, off + j);
      t /= a(off + k, off + k);
      a(off + k, off + j) = t;
      s += t * t;
    }
    s = a(off + j, off + j) - s;
    if (!(s > 0.0)) return false;
    a(off + j, off + j) = std::sqrt(s);
  }
  return true;
}

/// Solves R' x = b in place (R upper triangular, leading n x n block at (off, off)).
template <class Mat, class Vec>
bool solve_upper_transposed(const Mat& r, int off, int n, Vec& b, int boff) noexcept {
  for (int i = 0; i < n; ++i) {
    const double rii = r(off + i, off + i);
    if (rii == 0.0) return false;
    double s = b(boff + i);
    for (int k = 0; k < i; ++k) s -= r(off + k, off + i) * b(boff + k);
    b(boff + i) = s / rii;
  }
  return true;
}

/// Solves R x = b in place (R upper triangular, leading n x n block at (off, off)).
template <class Mat, class Vec>
bool solve_upper(const Mat& r, int off, int n, Vec& b, int boff) noexcept {
  for (int i = n - 1; i >= 0; --i) {
    const double rii = r(off + i, off + i);
    if (rii == 0.0) return false;
    double s = b(boff + i);
    for (int k = i + 1; k < n; ++k) s -= r(off + i, off + k) * b(boff + k);
    b(boff + i) = s / rii;
  }
  return true;
}

}  // namespace ogpoe::lbfgsb_detail
