// The L-BFGS-B test problems (objective + gradient), identical to generate.py, which produces the
// SciPy reference results for the same problems, starting points and bounds.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace ogpoe::lbfgsb_suite {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// Chained Rosenbrock: sum 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2.
struct Rosenbrock {
  template <int N>
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    double f = 0.0;
    g.setZero();
    for (int i = 0; i + 1 < N; ++i) {
      const double a = x(i + 1) - x(i) * x(i);
      const double b = 1.0 - x(i);
      f += 100.0 * a * a + b * b;
      g(i) += -400.0 * a * x(i) - 2.0 * b;
      g(i + 1) += 200.0 * a;
    }
    return f;
  }
};

/// Example problem of the reference distribution (driver1.f).
struct Driver1 {
  template <int N>
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    double s = 0.25 * (x(0) - 1.0) * (x(0) - 1.0);
    g.setZero();
    g(0) = 2.0 * (x(0) - 1.0);
    for (int i = 1; i < N; ++i) {
      const double t = x(i) - x(i - 1) * x(i - 1);
      s += t * t;
      g(i) += 8.0 * t;
      g(i - 1) += -16.0 * x(i - 1) * t;
    }
    return 4.0 * s;
  }
};

/// Extended Powell singular function (blocks of 4).
struct Powell {
  template <int N>
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    static_assert(N % 4 == 0);
    double f = 0.0;
    for (int k = 0; k < N; k += 4) {
      const double t1 = x(k) + 10 * x(k + 1), t2 = x(k + 2) - x(k + 3);
      const double t3 = x(k + 1) - 2 * x(k + 2), t4 = x(k) - x(k + 3);
      f += t1 * t1 + 5 * t2 * t2 + std::pow(t3, 4) + 10 * std::pow(t4, 4);
      g(k) = 2 * t1 + 40 * t4 * t4 * t4;
      g(k + 1) = 20 * t1 + 4 * t3 * t3 * t3;
      g(k + 2) = 10 * t2 - 8 * t3 * t3 * t3;
      g(k + 3) = -10 * t2 - 40 * t4 * t4 * t4;
    }
    return f;
  }
};

struct Beale {
  double operator()(const Vec<2>& x, Vec<2>& g) const {
    const double u = x(0), v = x(1);
    const double c[3] = {1.5, 2.25, 2.625};
    double f = 0.0;
    g.setZero();
    for (int k = 1; k <= 3; ++k) {
      const double r = c[k - 1] - u + u * std::pow(v, k);
      f += r * r;
      g(0) += 2 * r * (std::pow(v, k) - 1);
      g(1) += 2 * r * u * k * std::pow(v, k - 1);
    }
    return f;
  }
};

struct Wood {
  double operator()(const Vec<4>& x, Vec<4>& g) const {
    const double x1 = x(0), x2 = x(1), x3 = x(2), x4 = x(3);
    g(0) = -400 * x1 * (x2 - x1 * x1) - 2 * (1 - x1);
    g(1) = 200 * (x2 - x1 * x1) + 20.2 * (x2 - 1) + 19.8 * (x4 - 1);
    g(2) = -360 * x3 * (x4 - x3 * x3) - 2 * (1 - x3);
    g(3) = 180 * (x4 - x3 * x3) + 20.2 * (x4 - 1) + 19.8 * (x2 - 1);
    return 100 * std::pow(x2 - x1 * x1, 2) + std::pow(1 - x1, 2) + 90 * std::pow(x4 - x3 * x3, 2) +
           std::pow(1 - x3, 2) + 10.1 * (std::pow(x2 - 1, 2) + std::pow(x4 - 1, 2)) +
           19.8 * (x2 - 1) * (x4 - 1);
  }
};

/// Trid: sum (x_i - 1)^2 - sum x_i x_{i-1}; f* = -n(n+4)(n-1)/6.
struct Trid {
  template <int N>
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    double f = 0.0;
    for (int i = 0; i < N; ++i) {
      f += (x(i) - 1) * (x(i) - 1);
      g(i) = 2 * (x(i) - 1);
      if (i > 0) {
        f -= x(i) * x(i - 1);
        g(i) -= x(i - 1);
      }
      if (i + 1 < N) g(i) -= x(i + 1);
    }
    return f;
  }
};

/// Fletcher-Powell helical valley.
struct Helical {
  double operator()(const Vec<3>& x, Vec<3>& g) const {
    constexpr double kPi = 3.14159265358979323846;
    const double th = std::atan2(x(1), x(0)) / (2 * kPi);
    const double r = std::hypot(x(0), x(1));
    const double dth1 = -x(1) / (2 * kPi * r * r), dth2 = x(0) / (2 * kPi * r * r);
    const double e = x(2) - 10 * th;
    g(0) = 100 * (2 * e * (-10 * dth1) + 2 * (r - 1) * x(0) / r);
    g(1) = 100 * (2 * e * (-10 * dth2) + 2 * (r - 1) * x(1) / r);
    g(2) = 200 * e + 2 * x(2);
    return 100 * (e * e + (r - 1) * (r - 1)) + x(2) * x(2);
  }
};

struct StyblinskiTang {
  template <int N>
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    double f = 0.0;
    for (int i = 0; i < N; ++i) {
      const double v = x(i);
      f += v * v * v * v - 16 * v * v + 5 * v;
      g(i) = 0.5 * (4 * v * v * v - 32 * v + 5);
    }
    return 0.5 * f;
  }
};

/// f = 1/2 x'Ax - b'x with A tridiagonal (diag on the diagonal, -1 off it).
template <int N>
struct TridiagonalQuadratic {
  double diag = 2.0;
  Vec<N> b;
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    for (int i = 0; i < N; ++i) {
      double ax = diag * x(i);
      if (i > 0) ax -= x(i - 1);
      if (i + 1 < N) ax -= x(i + 1);
      g(i) = ax - b(i);
    }
    return 0.5 * x.dot(g) - 0.5 * b.dot(x);  // x'Ax = x'(g + b)
  }
  /// A x.
  void apply(const Vec<N>& x, Vec<N>& out) const {
    for (int i = 0; i < N; ++i) {
      out(i) = diag * x(i);
      if (i > 0) out(i) -= x(i - 1);
      if (i + 1 < N) out(i) -= x(i + 1);
    }
  }
};

/// f = 1/2 sum a_i x_i^2 - b'x with a_i = 10^(decades i / (N-1)) and b = a .* c.
template <int N>
struct DiagonalQuadratic {
  Vec<N> a, b;
  explicit DiagonalQuadratic(double decades) {
    for (int i = 0; i < N; ++i) {
      a(i) = std::pow(10.0, decades * i / (N - 1));
      b(i) = a(i) * std::cos(1.3 * i) * 2.0;
    }
  }
  double operator()(const Vec<N>& x, Vec<N>& g) const {
    g = (a.array() * x.array()).matrix() - b;
    return 0.5 * (a.array() * x.array().square()).sum() - b.dot(x);
  }
};

}  // namespace ogpoe::lbfgsb_suite
