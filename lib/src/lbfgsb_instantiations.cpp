// L-BFGS-B driven by a plain objective at the sizes the experts use (SARCOS: D=21, M=50 gives
// 21*50 inducing coordinates + 23 hyperparameters = 1073 variables; CTR: D=6, M=25 gives
// 6*25 + 8 = 158). The solvers themselves are compiled with their shapes (shape_*.cpp); this
// file shows the no-heap symbol check and the bare-metal builds minimize() with a second kind
// of objective.
#include <Eigen/Core>

#include "ogpoe/lbfgsb.hpp"
// The solvers are compiled with their shapes (when this build has them): linked, not compiled
// again here.
#if __has_include("ogpoe/shapes/21x50x1x200.hpp")
#include "ogpoe/shapes/21x50x1x200.hpp"
#endif
#if __has_include("ogpoe/shapes/6x25x3x200.hpp")
#include "ogpoe/shapes/6x25x3x200.hpp"
#endif

namespace ogpoe {
namespace reference {

/// Separable bound-constrained quadratic f(x) = 1/2 sum_i a_i (x_i - c_i)^2 with a_i = 1 + i/N.
template <int N>
struct DiagonalQuadratic {
  Eigen::Matrix<double, N, 1> centre;
  double operator()(const Eigen::Matrix<double, N, 1>& x,
                    Eigen::Matrix<double, N, 1>& gradient) const noexcept {
    double f = 0.0;
    for (int i = 0; i < N; ++i) {
      const double a = 1.0 + static_cast<double>(i) / N;
      const double r = x(i) - centre(i);
      gradient(i) = a * r;
      f += 0.5 * a * r * r;
    }
    return f;
  }
};

/// Minimises the quadratic centred at `centre` over [lower, upper] with a caller-owned solver.
template <int N>
LbfgsbResult fit_diagonal_quadratic(Lbfgsb<N>& solver, const Eigen::Matrix<double, N, 1>& centre,
                                    Eigen::Matrix<double, N, 1>& x,
                                    const Eigen::Matrix<double, N, 1>& lower,
                                    const Eigen::Matrix<double, N, 1>& upper) noexcept {
  DiagonalQuadratic<N> objective{centre};
  return solver.minimize(objective, x, lower, upper);
}

template LbfgsbResult fit_diagonal_quadratic<1073>(Lbfgsb<1073>&,
                                                   const Eigen::Matrix<double, 1073, 1>&,
                                                   Eigen::Matrix<double, 1073, 1>&,
                                                   const Eigen::Matrix<double, 1073, 1>&,
                                                   const Eigen::Matrix<double, 1073, 1>&);
template LbfgsbResult fit_diagonal_quadratic<158>(Lbfgsb<158>&,
                                                  const Eigen::Matrix<double, 158, 1>&,
                                                  Eigen::Matrix<double, 158, 1>&,
                                                  const Eigen::Matrix<double, 158, 1>&,
                                                  const Eigen::Matrix<double, 158, 1>&);

}  // namespace reference
}  // namespace ogpoe
