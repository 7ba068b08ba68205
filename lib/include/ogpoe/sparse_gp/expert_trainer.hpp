// The online update of one expert: maximise the online free energy (sparse_gp/online_bound.hpp)
// over (log theta, Z) with the project's L-BFGS-B, then install q(u_b) and the prediction cache.
// One trainer (workspace + optimiser) serves every expert of a model: experts hold only state.
// A failed update (non-finite data, factorisation failure, optimiser failure) leaves the expert
// exactly as it was.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/sparse_gp/expert.hpp"
#include "ogpoe/sparse_gp/inducing_selection.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

template <int D, int M, int R, int MaxN>
class ExpertTrainer {
 public:
  static constexpr int kHyper = D + 2;
  static constexpr int kVars = kHyper + D * M;  ///< 1073 at D = 21, M = 50
  using Expert = SparseGpExpert<D, M, R>;
  using Bound = OnlineBound<D, M, R, MaxN>;
  using Vec = Eigen::Matrix<double, kVars, 1>;
  using MatDM = Eigen::Matrix<double, D, M>;

  /// Online update of `expert` with the batch (X: D x n column-major, Y: R x n column-major).
  /// Before the first update the caller sets expert.hyper (the starting hyperparameters) and, for
  /// options.keep_initial_inducing, expert.Z; later updates start from the expert's own state.
  Status update(Expert& expert, const double* X, const double* Y, int n,
                const ExpertFitOptions& options, ExpertUpdateReport* report = nullptr) noexcept;

  /// Access for tests and benchmarks: the bound evaluated by the last update.
  Bound& bound() noexcept { return bound_; }

 private:
  struct Objective {
    ExpertTrainer* self;
    double operator()(const Vec& x, Vec& g) noexcept { return self->objective(x, g); }
  };

  // -F/(nR) plus the weak log-hyperparameter priors; gradient packed like x.
  double objective(const Vec& x, Vec& g) noexcept;

  static void pack(const GpHyperparameters<D>& th, const MatDM& Z, Vec& x) noexcept {
    x(0) = th.kernel.log_sf2;
    x.template segment<D>(1) = th.kernel.log_ell;
    x(D + 1) = th.log_sn2;
    x.template tail<D * M>() = Eigen::Map<const Eigen::Matrix<double, D * M, 1>>(Z.data());
  }
  static void unpack(const Vec& x, GpHyperparameters<D>& th, MatDM& Z) noexcept {
    th.kernel.log_sf2 = x(0);
    th.kernel.log_ell = x.template segment<D>(1);
    th.log_sn2 = x(D + 1);
    Eigen::Map<Eigen::Matrix<double, D * M, 1>>(Z.data()) = x.template tail<D * M>();
  }

  void initial_inducing(const Expert& expert, const ExpertFitOptions& options) noexcept;
  void set_bounds(const Expert& expert, const ExpertFitOptions& o) noexcept;
  void commit(Expert& e, double F, int n) noexcept;

  Bound bound_;
  Lbfgsb<kVars> optimizer_;
  InducingSelector<D, M, M + MaxN> selector_;
  Eigen::Matrix<double, D, M + MaxN> candidates_;
  Vec x_ = Vec::Zero(), lower_ = Vec::Zero(), upper_ = Vec::Zero();
  Eigen::Matrix<double, kHyper, 1> prior_mean_ = Eigen::Matrix<double, kHyper, 1>::Zero();
  GpHyperparameters<D> theta0_, theta_;
  MatDM Z0_ = MatDM::Zero(), Z_ = MatDM::Zero();
  typename Bound::Gradient grad_;
  typename Bound::Posterior post_;
  double scale_ = 1.0;
  double jitter_ = 1e-6;
  const ExpertFitOptions* options_ = nullptr;
};

// Out of line (not implicitly inline): `extern template class ExpertTrainer<...>` in
// ogpoe/precompiled.hpp then keeps the shipped shapes out of every other translation unit.
template <int D, int M, int R, int MaxN>
Status ExpertTrainer<D, M, R, MaxN>::update(Expert& expert, const double* X, const double* Y, int n,
                                            const ExpertFitOptions& options,
                                            ExpertUpdateReport* report) noexcept {
  ExpertUpdateReport local;
  ExpertUpdateReport& rep = report != nullptr ? *report : local;
  rep = ExpertUpdateReport{};
  if (!(options.forgetting > 0.0 && options.forgetting <= 1.0)) return Status::InvalidArgument;
  Status st = bound_.set_batch(X, Y, n);
  if (st != Status::Ok) return st;
  bound_.subtract_mean(expert.mean_function);
  if (expert.has_posterior) {
    bound_.set_old_posterior(expert.Z, expert.P, expert.H, expert.const_term);
    // Frozen Z: the update keeps the expert's own inducing inputs, so Z_b == Z_a exactly.
    bound_.set_shared_inducing(options.freeze_inducing);
    if (options.forgetting < 1.0)
      bound_.temper_old_posterior(std::pow(options.forgetting, static_cast<double>(n)));
  } else {
    bound_.clear_old_posterior();
  }
  theta0_ = expert.hyper;
  initial_inducing(expert, options);
  pack(theta0_, Z0_, x_);
  set_bounds(expert, options);

  double jitter = options.jitter_relative;
  // Jitter escalation: a failed attempt restarts from the same point with 100x the jitter.
  for (int attempt = 0; attempt<3; ++attempt, jitter = jitter> 0.0 ? jitter * 100.0 : 1e-8) {
    pack(theta0_, Z0_, x_);
    x_ = x_.cwiseMax(lower_).cwiseMin(upper_);
    scale_ = 1.0 / (static_cast<double>(n) * static_cast<double>(R));
    jitter_ = jitter;
    options_ = &options;
    bool optimised = true;
    // Closed form (docs/math.md 6, "Closed form"): nothing to optimise, or no iteration allowed.
    // With theta and Z fixed at the start, q(u_b) is the bound's optimum in closed form (B6-B8), so
    // the update is the greedy Z selection, one bound evaluation without gradient and the
    // posterior; an optimiser call with max_iterations = 0 would only add one evaluation with the
    // full gradient and return its start.
    const bool nothing_to_optimise =
        options.freeze_hyperparameters && (options.freeze_inducing || !options.optimize_inducing);
    if (!nothing_to_optimise && options.max_iterations > 0) {
      LbfgsbOptions lo;
      lo.max_iterations = options.max_iterations;
      lo.max_evaluations = options.max_evaluations;
      lo.factr = options.factr;
      lo.pgtol = options.pgtol;
      Objective objective{this};
      const LbfgsbResult res = optimizer_.minimize(objective, x_, lower_, upper_, lo);
      rep.iterations = res.iterations;
      rep.evaluations = res.evaluations;
      rep.optimizer_status = static_cast<int>(res.status);
      optimised = std::isfinite(res.f) && res.status != LbfgsbStatus::NonFinite &&
                  res.status != LbfgsbStatus::InvalidBounds;
    }
    if (!optimised) continue;
    unpack(x_, theta_, Z_);
    double F = 0.0;
    if (!bound_.evaluate(theta_, Z_, jitter_, F, nullptr)) continue;
    bound_.posterior(post_);
    if (!post_.P.allFinite() || !post_.H.allFinite() || !post_.alpha.allFinite() ||
        !post_.Cvar.allFinite() || !std::isfinite(post_.const_term))
      continue;
    commit(expert, F, n);
    rep.free_energy = F;
    rep.jitter = jitter;
    return Status::Ok;
  }
  return Status::OptimizerFailed;
}

template <int D, int M, int R, int MaxN>
double ExpertTrainer<D, M, R, MaxN>::objective(const Vec& x, Vec& g) noexcept {
  unpack(x, theta_, Z_);
  double F = 0.0;
  if (!bound_.evaluate(theta_, Z_, jitter_, F, &grad_)) {
    g.setZero();
    return std::numeric_limits<double>::quiet_NaN();
  }
  double value = -F;
  g(0) = -grad_.log_sf2;
  g.template segment<D>(1) = -grad_.log_ell;
  g(D + 1) = -grad_.log_sn2;
  g.template tail<D * M>() = -Eigen::Map<const Eigen::Matrix<double, D * M, 1>>(grad_.Z.data());
  const double s = options_->log_prior_std;
  if (s > 0.0) {
    const double w = 1.0 / (s * s);
    for (int i = 0; i < kHyper; ++i) {
      const double diff = x(i) - prior_mean_(i);
      value += 0.5 * w * diff * diff;
      g(i) += w * diff;
    }
  }
  g *= scale_;
  return value * scale_;
}

template <int D, int M, int R, int MaxN>
void ExpertTrainer<D, M, R, MaxN>::initial_inducing(const Expert& expert,
                                                    const ExpertFitOptions& options) noexcept {
  // Frozen inducing inputs keep the expert's Z, except on its very first update (no Z yet).
  if (options.keep_initial_inducing || (options.freeze_inducing && expert.has_posterior)) {
    Z0_ = expert.Z;
    return;
  }
  int count = 0;
  if (expert.has_posterior) {
    candidates_.leftCols(M) = expert.Z;
    count = M;
  }
  const int n = bound_.batch_size();
  candidates_.middleCols(count, n) = bound_.inputs().leftCols(n);
  count += n;
  selector_.select(theta0_.kernel, candidates_, count, Z0_);
}

template <int D, int M, int R, int MaxN>
void ExpertTrainer<D, M, R, MaxN>::set_bounds(const Expert& expert,
                                              const ExpertFitOptions& o) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  prior_mean_ = x_.template head<kHyper>();
  if (o.freeze_hyperparameters) {
    lower_.template head<kHyper>() = x_.template head<kHyper>();
    upper_.template head<kHyper>() = x_.template head<kHyper>();
  } else {
    lower_(0) = std::log(o.signal_variance_lower);
    upper_(0) = std::log(o.signal_variance_upper);
    lower_.template segment<D>(1).setConstant(std::log(o.lengthscale_lower));
    upper_.template segment<D>(1).setConstant(
        o.lengthscale_upper < inf ? std::log(o.lengthscale_upper) : inf);
    lower_(D + 1) = std::log(o.noise_variance_lower);
    upper_(D + 1) = std::log(o.noise_variance_upper);
  }
  // optimize_inducing false: Z stays at the greedy selection of this update (docs/math.md 6,
  // "Optimising Z online"); freeze_inducing: at the expert's own Z.
  if (o.freeze_inducing || !o.optimize_inducing) {
    lower_.template tail<D * M>() = x_.template tail<D * M>();
    upper_.template tail<D * M>() = x_.template tail<D * M>();
    return;
  }
  // Box: bounding box of the batch, the old inducing inputs and the start, widened by the margin.
  const int n = bound_.batch_size();
  Eigen::Matrix<double, D, 1> lo = Z0_.rowwise().minCoeff();
  Eigen::Matrix<double, D, 1> hi = Z0_.rowwise().maxCoeff();
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(bound_.inputs().col(i));
    hi = hi.cwiseMax(bound_.inputs().col(i));
  }
  if (expert.has_posterior) {
    lo = lo.cwiseMin(expert.Z.rowwise().minCoeff());
    hi = hi.cwiseMax(expert.Z.rowwise().maxCoeff());
  }
  for (int j = 0; j < M; ++j) {
    for (int d = 0; d < D; ++d) {
      lower_(kHyper + j * D + d) = lo(d) - o.inducing_margin;
      upper_(kHyper + j * D + d) = hi(d) + o.inducing_margin;
    }
  }
}

template <int D, int M, int R, int MaxN>
void ExpertTrainer<D, M, R, MaxN>::commit(Expert& e, double F, int n) noexcept {
  e.hyper = theta_;
  e.Z = Z_;
  e.P = post_.P;
  e.H = post_.H;
  e.const_term = post_.const_term;
  e.alpha = post_.alpha;
  e.Cvar = post_.Cvar;
  e.refresh_prediction_geometry();
  e.has_posterior = true;
  e.samples_seen += n;
  e.last_free_energy = F;
}

}  // namespace ogpoe
