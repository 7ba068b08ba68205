// The models of the CTR experiments, shared by the runtime driver and the direct driver.
#pragma once

#include <cmath>
#include <memory>

#include "ctr_experiments.hpp"
#include "data_mean.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/6x25x3x200.hpp"

namespace ogpoe::ctr::experiments {

// The model shape of the brief: D = 6 joints, M = 25 inducing points, R = 3 shared outputs,
// K = 64 experts. The first batch is the 50 initialisation samples, every later batch is one
// measurement (the runtime's worker trains on each sample as it arrives). MaxBatch = 200: the
// capacity of the shape lib/ precompiles (ogpoe/shapes/6x25x3x200.hpp), so it is linked here.
inline constexpr int kMaxBatch = 200;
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

/// The reservoir fit's workspace of a model in the library's default configuration
/// (OgpoeModel::attach_hyper_fit; about 4 MB at this shape), allocated once at start-up; none for
/// the paper's configuration, which has no reservoir fit.
inline std::unique_ptr<Model::HyperFit> attach_fit_workspace(const ExperimentOptions& o, Model& m) {
  if (!o.library_default) return nullptr;
  auto fit = std::make_unique<Model::HyperFit>();
  m.attach_hyper_fit(fit.get());
  return fit;
}

/// The configuration of one GP model: the shared options, then that model's overrides.
inline Model::Config model_config(const ExperimentOptions& o, const JointVector& offset,
                                  const ModelFitOverrides& v = {}) noexcept {
  Model::Config c = o.library_default ? Model::Config{} : Model::Config::paper();
  const Model::Config library;  // the default's values, for what library_default leaves alone
  if (v.lambda > 0 || !o.library_default || o.lambda_given)
    c.lambda = v.lambda > 0 ? v.lambda : o.lambda;
  // The worker thread trains off the RT loop, so the default's reservoir fit runs inside
  // add_batch there (its CPU counts in the update time) instead of on a third thread.
  if (o.library_default) c.reservoir_fit_deferred = false;
  c.input_offset = offset;
  for (int j = 0; j < 3; ++j) {
    c.input_scale(j) = o.beta_scale_m;
    c.input_scale(j + 3) = o.alpha_scale_rad;
  }
  c.fit.signal_variance_upper =
      v.signal_variance_upper_mm2 > 0 ? v.signal_variance_upper_mm2 : o.signal_variance_upper_mm2;
  c.fit.max_iterations = v.max_iterations >= 0 ? v.max_iterations
                         : (o.library_default && !o.max_iterations_given)
                             ? library.fit.max_iterations
                             : o.max_iterations;
  c.fit.noise_variance_lower =
      v.noise_variance_lower_mm2 > 0 ? v.noise_variance_lower_mm2 : o.noise_variance_lower_mm2;
  c.fit.noise_variance_upper =
      v.noise_variance_upper_mm2 > 0 ? v.noise_variance_upper_mm2 : o.noise_variance_upper_mm2;
  if (v.lengthscale_lower > 0) c.fit.lengthscale_lower = v.lengthscale_lower;
  if (v.lengthscale_upper > 0) c.fit.lengthscale_upper = v.lengthscale_upper;
  if (v.log_prior_std >= 0) c.fit.log_prior_std = v.log_prior_std;
  if (v.shared_hyper_after_samples >= 0)
    c.shared_hyper_after_samples = v.shared_hyper_after_samples;
  if (v.frozen_max_iterations >= 0) c.frozen_max_iterations = v.frozen_max_iterations;
  if (v.fusion_nearest >= 0) c.fusion_nearest = v.fusion_nearest;
  if (v.global_expert >= 0) c.global_expert = v.global_expert != 0 && c.shared_hyper_from_reservoir;
  c.fit.forgetting = v.forgetting > 0    ? v.forgetting
                     : o.library_default ? library.fit.forgetting
                                         : o.forgetting;
  return c;
}

}  // namespace ogpoe::ctr::experiments
