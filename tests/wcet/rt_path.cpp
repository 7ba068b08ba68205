// The RT-path and training-step entry points, one non-inlined function each. This TU is compiled
// with -fstack-usage (tests/wcet/CMakeLists.txt): test_memory_bounds.cpp reads the resulting .su
// file, and callgrind counts each function by name (test_callgrind.cpp). Like lib/, it uses no
// heap, exceptions or OS, so the cortex-m7 build (tests/wcet/m7) compiles it unchanged.
#include "wcet_shapes.hpp"

namespace ogpoe::wcet {

double SarcosObjective::operator()(const SarcosVec& x, SarcosVec& g) noexcept {
  if (hook != nullptr) hook(context, 0);
  constexpr int D = kSarcosD, M = kSarcosM;
  theta.kernel.log_sf2 = x(0);
  theta.kernel.log_ell = x.segment<D>(1);
  theta.log_sn2 = x(D + 1);
  Eigen::Map<Eigen::Matrix<double, D * M, 1>>(Z.data()) = x.tail<D * M>();
  double F = 0.0;
  double value = std::numeric_limits<double>::quiet_NaN();
  if (bound->evaluate(theta, Z, jitter_relative, F, &grad)) {
    g(0) = -grad.log_sf2;
    g.segment<D>(1) = -grad.log_ell;
    g(D + 1) = -grad.log_sn2;
    g.tail<D * M>() = -Eigen::Map<const Eigen::Matrix<double, D * M, 1>>(grad.Z.data());
    g *= scale;
    value = -F * scale;
  } else {
    g.setZero();
  }
  if (hook != nullptr) hook(context, 1);
  return value;
}

__attribute__((noinline)) bool predict_sarcos(const SarcosModel::Snapshot& s, const double* x,
                                              double* mean, double* variance) noexcept {
  return s.predict(x, mean, variance);
}

__attribute__((noinline)) bool predict_ctr(const CtrModel::Snapshot& s, const double* x,
                                           double* mean, double* variance) noexcept {
  return s.predict(x, mean, variance);
}

__attribute__((noinline)) bool evaluate_bound_sarcos(
    SarcosBound& bound, const GpHyperparameters<kSarcosD>& theta,
    const Eigen::Matrix<double, kSarcosD, kSarcosM>& Z, double jitter, double& F,
    SarcosBound::Gradient* grad) noexcept {
  return bound.evaluate(theta, Z, jitter, F, grad);
}

__attribute__((noinline)) Status update_sarcos(SarcosTrainer& trainer, SarcosExpert& expert,
                                               const double* X, const double* Y, int n,
                                               const ExpertFitOptions& options,
                                               ExpertUpdateReport* report) noexcept {
  return trainer.update(expert, X, Y, n, options, report);
}

__attribute__((noinline)) LbfgsbResult minimize_sarcos(SarcosLbfgsb& optimizer,
                                                       SarcosObjective& objective, SarcosVec& x,
                                                       const SarcosVec& lower,
                                                       const SarcosVec& upper,
                                                       const LbfgsbOptions& options) noexcept {
  return optimizer.minimize(objective, x, lower, upper, options);
}

}  // namespace ogpoe::wcet
