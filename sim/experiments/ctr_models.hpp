// The models of the CTR experiments, shared by the runtime driver and the direct driver.
#pragma once

#include <cmath>

#include "ctr_experiments.hpp"
#include "data_mean.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ogpoe_model.hpp"

namespace ogpoe::ctr::experiments {

// The model shape of the brief: D = 6 joints, M = 25 inducing points, R = 3 shared outputs,
// K = 64 experts. MaxBatch = 50: the first batch is the 50 initialisation samples, every later
// batch is one measurement (the runtime's worker trains on each sample as it arrives).
inline constexpr int kMaxBatch = 50;
using Model = OgpoeModel<6, 25, 3, 64, kMaxBatch>;

// Hybrid mode: m(q) = Cosserat tip in mm. The solver keeps a warm start, hence the mutable
// context behind the const pointer the MeanFunction interface passes: every thread that
// evaluates the mean needs its own CosseratMean (the worker's for training, the RT loop's for
// prediction).
struct CosseratMean {
  CosseratModel* model = nullptr;
  long failures = 0;
  static void evaluate(const double* x, double* out, const void* context) noexcept {
    auto* c = const_cast<CosseratMean*>(static_cast<const CosseratMean*>(context));
    TipState tip;
    const JointVector q = Eigen::Map<const JointVector>(x);
    if (c->model->solve(q, tip) != Status::Ok) ++c->failures;
    for (int r = 0; r < 3; ++r) out[r] = 1e3 * tip.position_m(r);
  }
};

inline Model::Config model_config(const ExperimentOptions& o, const JointVector& offset) noexcept {
  Model::Config c;
  c.lambda = o.lambda;
  c.input_offset = offset;
  for (int j = 0; j < 3; ++j) {
    c.input_scale(j) = o.beta_scale_m;
    c.input_scale(j + 3) = o.alpha_scale_rad;
  }
  c.fit.signal_variance_upper = o.signal_variance_upper_mm2;
  c.fit.max_iterations = o.max_iterations;
  return c;
}

}  // namespace ogpoe::ctr::experiments
