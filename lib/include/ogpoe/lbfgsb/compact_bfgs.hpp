// Compact limited-memory BFGS matrix (Byrd, Nocedal & Schnabel 1994; BLNZ95 §3):
//   B = theta I - W M W',  W = [Y  theta S]  (n x 2m),                                   (4)
//   M = [ -D   L'        ]^-1                                                            (5)
//       [  L   theta S'S ]
// with D = diag(s_i' y_i) and L the strictly lower triangle of S'Y. The pairs live in a ring buffer
// of m columns; S'Y (lower triangle) and S'S (upper triangle) are updated in O(n m) per iteration.
// M is never formed: products with it use the factorisation of T = theta S'S + L D^-1 L' (formt)
// and the block elimination of bmv, exactly as the reference code does.
#pragma once

#include <Eigen/Core>

#include "ogpoe/lbfgsb/dense.hpp"
#include "ogpoe/lbfgsb/views.hpp"

namespace ogpoe::lbfgsb_detail {

class CompactBfgs {
 public:
  /// Over caller-owned arrays: ws, wy n x m; square 3 m x m (S'Y, S'S, T's factor).
  CompactBfgs(int n, int m, double* ws, double* wy, double* square) noexcept
      : ws_(ws, n, m),
        wy_(wy, n, m),
        sy_(square, m, m),
        ss_(square + m * m, m, m),
        wt_(square + 2 * m * m, m, m),
        m_(m) {}

  /// Forgets every correction pair (B = I).
  void reset() noexcept {
    col_ = 0;
    head_ = 0;
    theta_ = 1.0;
  }

  int col() const noexcept { return col_; }
  double theta() const noexcept { return theta_; }
  /// Ring-buffer column of the j-th oldest pair (j = 0 .. col-1).
  int column(int j) const noexcept { return (head_ + j) % m_; }
  int capacity() const noexcept { return m_; }
  const Mat& ws() const noexcept { return ws_; }
  const Mat& wy() const noexcept { return wy_; }
  /// (S'Y)(i, j) for i >= j, pairs in age order.
  double sy(int i, int j) const noexcept { return sy_(i, j); }

  /// Appends the pair (s, y) with s'y = sty > 0, y'y = yty, s's = sts (dropping the oldest when
  /// full) and sets theta = y'y / s'y (docs/lbfgsb.md (6)). Reference routine matupd.
  /// Returns true when the oldest pair was dropped.
  bool update(const Vec& s, const Vec& y, double sty, double yty, double sts) noexcept {
    int tail;
    const bool full = (col_ == m_);
    if (!full) {
      tail = (head_ + col_) % m_;
      ++col_;
    } else {
      tail = head_;
      head_ = (head_ + 1) % m_;
    }
    ws_.col(tail) = s;
    wy_.col(tail) = y;
    theta_ = yty / sty;
    if (full) {
      // Drop the oldest pair: shift the upper triangle of S'S and the lower triangle of S'Y.
      shift_up_left(ss_, m_);
      shift_up_left(sy_, m_);
    }
    const int last = col_ - 1;
    for (int j = 0; j < last; ++j) {
      const int c = column(j);
      sy_(last, j) = s.dot(wy_.col(c));
      ss_(j, last) = ws_.col(c).dot(s);
    }
    ss_(last, last) = sts;
    sy_(last, last) = sty;
    return full;
  }

  /// Factors T = theta S'S + L D^-1 L' = J J' (upper Cholesky J' stored in wt). Reference formt.
  bool form_t() noexcept {
    for (int j = 0; j < col_; ++j) wt_(0, j) = theta_ * ss_(0, j);
    for (int i = 1; i < col_; ++i) {
      for (int j = i; j < col_; ++j) {
        double s = 0.0;
        for (int k = 0; k < i; ++k) s += sy_(i, k) * sy_(j, k) / sy_(k, k);
        wt_(i, j) = s + theta_ * ss_(i, j);
      }
    }
    return cholesky_upper(wt_, 0, col_);
  }

  /// p = M v on the leading 2 col entries (v = [v_Y; v_S]). Reference bmv, from the factorisation
  ///   M^-1 = [ D^1/2      0 ] [ -D^1/2  D^-1/2 L' ]
  ///          [ -L D^-1/2  J ] [  0      J'        ]
  /// i.e. two block-triangular solves costing O(m^2).
  bool times_middle(const Vec& v, Vec& p) const noexcept {
    if (col_ == 0) return true;
    const int c = col_;
    p(c) = v(c);
    for (int i = 1; i < c; ++i) {
      double s = 0.0;
      for (int k = 0; k < i; ++k) s += sy_(i, k) * v(k) / sy_(k, k);
      p(c + i) = v(c + i) + s;
    }
    if (!solve_upper_transposed(wt_, 0, c, p, c)) return false;
    for (int i = 0; i < c; ++i) p(i) = v(i) / std::sqrt(sy_(i, i));
    if (!solve_upper(wt_, 0, c, p, c)) return false;
    for (int i = 0; i < c; ++i) p(i) = -p(i) / std::sqrt(sy_(i, i));
    for (int i = 0; i < c; ++i) {
      double s = 0.0;
      for (int k = i + 1; k < c; ++k) s += sy_(k, i) * p(c + k) / sy_(i, i);
      p(i) += s;
    }
    return true;
  }

 private:
  Mat ws_;  // S, ring buffer
  Mat wy_;  // Y, ring buffer
  Mat sy_;  // S'Y in age order (lower triangle used)
  Mat ss_;  // S'S in age order (upper triangle used)
  Mat wt_;  // upper Cholesky factor of T
  int m_;
  double theta_ = 1.0;
  int col_ = 0;
  int head_ = 0;
};

}  // namespace ogpoe::lbfgsb_detail
