// The library's templates instantiated at the paper's shapes (SARCOS: D=21, M=50; CTR: D=6, M=25).
// This translation unit is what the no-heap symbol check and the bare-metal presets compile; it
// must stay free of OS, heap and exception use, like everything in lib/.
#include <Eigen/Core>

#include "ogpoe/cholesky.hpp"
#include "ogpoe/se_ard_kernel.hpp"

namespace ogpoe {
namespace reference {

/// Prior Gram matrix of the inducing inputs and its jittered Cholesky factor (an expert's K_uu).
template <int D, int M>
Status factor_inducing_gram(const SeArdKernel<D>& kernel, const Eigen::Matrix<double, D, M>& Z,
                            Eigen::Matrix<double, M, M>& Kuu, Eigen::Matrix<double, M, M>& L) {
  kernel.cross(Z, Z, Kuu);
  double jitter = 0.0;
  return cholesky_with_jitter(Kuu, L, JitterPolicy{}, jitter);
}

template Status factor_inducing_gram<21, 50>(const SeArdKernel<21>&,
                                             const Eigen::Matrix<double, 21, 50>&,
                                             Eigen::Matrix<double, 50, 50>&,
                                             Eigen::Matrix<double, 50, 50>&);
template Status factor_inducing_gram<6, 25>(const SeArdKernel<6>&,
                                            const Eigen::Matrix<double, 6, 25>&,
                                            Eigen::Matrix<double, 25, 25>&,
                                            Eigen::Matrix<double, 25, 25>&);

}  // namespace reference
}  // namespace ogpoe
