// Forward-mode dual numbers with a fixed number of derivative directions (no heap).
// The Cosserat shooting map is written once as a template; evaluating it on Dual<N> yields the
// exact derivative of the *discrete* RK4 map (RK methods commute with linearisation), so Newton
// sees the true Jacobian of the residual it drives to zero and converges quadratically.
#pragma once

#include <cmath>

namespace ogpoe::ctr {

template <int N>
struct Dual {
  static_assert(N > 0, "at least one derivative direction");
  double v = 0.0;
  double d[static_cast<unsigned>(N)] = {};

  constexpr Dual() noexcept = default;
  constexpr Dual(double value) noexcept : v(value) {}  // NOLINT: implicit lift of constants
  /// A variable: value `value`, unit derivative along direction `dir`.
  static Dual variable(double value, int dir) noexcept {
    Dual r(value);
    r.d[dir] = 1.0;
    return r;
  }

  Dual& operator+=(const Dual& b) noexcept {
    v += b.v;
    for (int i = 0; i < N; ++i) d[i] += b.d[i];
    return *this;
  }
  Dual& operator-=(const Dual& b) noexcept {
    v -= b.v;
    for (int i = 0; i < N; ++i) d[i] -= b.d[i];
    return *this;
  }
  Dual& operator*=(const Dual& b) noexcept {
    for (int i = 0; i < N; ++i) d[i] = d[i] * b.v + v * b.d[i];
    v *= b.v;
    return *this;
  }
  Dual& operator*=(double s) noexcept {
    v *= s;
    for (int i = 0; i < N; ++i) d[i] *= s;
    return *this;
  }
};

template <int N>
inline Dual<N> operator-(Dual<N> a) noexcept {
  a.v = -a.v;
  for (int i = 0; i < N; ++i) a.d[i] = -a.d[i];
  return a;
}
template <int N>
inline Dual<N> operator+(Dual<N> a, const Dual<N>& b) noexcept {
  return a += b;
}
template <int N>
inline Dual<N> operator-(Dual<N> a, const Dual<N>& b) noexcept {
  return a -= b;
}
template <int N>
inline Dual<N> operator*(Dual<N> a, const Dual<N>& b) noexcept {
  return a *= b;
}
template <int N>
inline Dual<N> operator+(Dual<N> a, double b) noexcept {
  a.v += b;
  return a;
}
template <int N>
inline Dual<N> operator+(double b, Dual<N> a) noexcept {
  a.v += b;
  return a;
}
template <int N>
inline Dual<N> operator-(Dual<N> a, double b) noexcept {
  a.v -= b;
  return a;
}
template <int N>
inline Dual<N> operator-(double b, const Dual<N>& a) noexcept {
  return Dual<N>(b) - a;
}
template <int N>
inline Dual<N> operator*(Dual<N> a, double s) noexcept {
  return a *= s;
}
template <int N>
inline Dual<N> operator*(double s, Dual<N> a) noexcept {
  return a *= s;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) noexcept {
  Dual<N> r;
  r.v = a.v / b.v;
  const double inv = 1.0 / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
template <int N>
inline Dual<N> operator/(Dual<N> a, double s) noexcept {
  return a *= (1.0 / s);
}
template <int N>
inline Dual<N> sin(const Dual<N>& a) noexcept {
  Dual<N> r;
  r.v = std::sin(a.v);
  const double c = std::cos(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = c * a.d[i];
  return r;
}
template <int N>
inline Dual<N> cos(const Dual<N>& a) noexcept {
  Dual<N> r;
  r.v = std::cos(a.v);
  const double s = -std::sin(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = s * a.d[i];
  return r;
}

/// Whether a scalar is exactly zero including every derivative (a segment of zero length whose
/// ends do not move with the parameters can be skipped without changing any derivative).
inline bool is_exact_zero(double x) noexcept {
  return x == 0.0;
}
template <int N>
inline bool is_exact_zero(const Dual<N>& x) noexcept {
  if (x.v != 0.0) return false;
  for (int i = 0; i < N; ++i)
    if (x.d[i] != 0.0) return false;
  return true;
}

/// Value part of a scalar (identity for double).
inline double value_of(double x) noexcept {
  return x;
}
template <int N>
inline double value_of(const Dual<N>& x) noexcept {
  return x.v;
}

}  // namespace ogpoe::ctr
