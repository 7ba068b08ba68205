// The reservoir fit of the shared theta as a job (docs/model.md, "Shared hyperparameters from a
// reservoir"; docs/math.md 7, eqs. H1-H3). The model copies the reservoir sample, the two starts
// and the bounds in (OgpoeModel::add_batch), run() fits theta by the exact GP's marginal likelihood
// (exact_hyper_fit.hpp), and the model adopts the result (OgpoeModel::adopt_hyper_fit). run()
// touches nothing but this object, so a caller may run it on another thread while the model goes
// on learning (OgpoeConfig::reservoir_fit_deferred): the fit's O(n^3) work, about a second at 400
// rows and D = 21, leaves the update path. The object is the caller's: its two n x n arrays (2.6 MB
// at n = 400) are not part of every model.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/sparse_gp/exact_hyper_fit.hpp"
#include "ogpoe/sparse_gp/global_expert.hpp"
#include "ogpoe/sparse_gp/types.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

/// N: the most rows; NOpt: the solver's size, any NOpt >= D + 2 (the model uses its expert
/// trainer's, so that no further L-BFGS-B size is compiled; the extra coordinates stay at 0);
/// G: the global expert's inducing capacity (sparse_gp/global_expert.hpp).
template <int D, int R, int N, int NOpt, int G>
class ReservoirFit {
 public:
  using GlobalCache = GlobalPredictor<D, G, R>;
  static_assert(NOpt >= D + 2, "the solver needs room for theta");

  /// Sets a job up (the model's part): n rows of X (D x n) and Y (R x n), column-major; both
  /// starts; the bounds; NLML evaluations per start. InvalidArgument for n outside [2, N].
  Status set_up(const double* X, const double* Y, int n, const GpHyperparameters<D>& cold,
                const GpHyperparameters<D>& warm, const ExpertFitOptions& bounds,
                int evaluations) noexcept {
    done_ = false;
    global_wanted_ = false;
    global_only_ = false;
    if (n < 2 || n > N || X == nullptr || Y == nullptr) return Status::InvalidArgument;
    for (int i = 0; i < n * D; ++i) X_.data()[i] = X[i];
    for (int i = 0; i < n * R; ++i) Y_.data()[i] = Y[i];
    n_ = n;
    cold_ = cold;
    warm_ = warm;
    bounds_ = bounds;
    evaluations_ = evaluations;
    return Status::Ok;
  }
  /// Also build the global expert (sparse_gp/global_expert.hpp) in the same run(): its theta
  /// fitted from the same cold start (l = sqrt(D)) and from `warm`, within `bounds` (the model
  /// passes the configured bounds, without the local experts' l <= 2 lambda cap), then its
  /// posterior on the job's rows at bounds.jitter_relative. Call after set_up().
  void want_global(const GpHyperparameters<D>& warm, const ExpertFitOptions& bounds) noexcept {
    global_wanted_ = true;
    global_warm_ = warm;
    global_bounds_ = bounds;
  }
  /// Instead of fitting anything, only rebuild the global expert on the job's rows under
  /// `theta` (its current theta; OgpoeConfig::global_rebuild_samples). result() is then the
  /// shared theta the job was set up with. Call after set_up().
  void want_global_only(const GpHyperparameters<D>& theta,
                        const ExpertFitOptions& bounds) noexcept {
    want_global(theta, bounds);
    global_only_ = true;
  }
  bool global_only() const noexcept { return global_only_; }

  /// Fits from both starts; the lower NLML wins (a cold start can end on the plateau where every
  /// lengthscale is far below the sample spacing; a warm start alone walks the ARD lengthscales
  /// off to their bounds over the refits). OptimizerFailed when neither start gave a finite NLML.
  Status run() noexcept {
    if (global_only_) {
      result_ = warm_;
      status_ = Status::Ok;
      global_result_ = global_warm_;
      global_status_ = builder_.build(global_result_, X_.data(), Y_.data(), n_,
                                      global_bounds_.jitter_relative, global_);
      done_ = true;
      return status_;
    }
    status_ = fit_two_starts(cold_, warm_, bounds_, result_);
    if (global_wanted_) {
      GpHyperparameters<D> cold_global = cold_;
      cold_global.kernel.log_ell.setConstant(
          std::log(std::fmin(std::sqrt(static_cast<double>(D)), global_bounds_.lengthscale_upper)));
      global_status_ = fit_two_starts(cold_global, global_warm_, global_bounds_, global_result_);
      if (global_status_ == Status::Ok)
        global_status_ = builder_.build(global_result_, X_.data(), Y_.data(), n_,
                                        global_bounds_.jitter_relative, global_);
    }
    done_ = true;
    return status_;
  }

  /// True once run() has finished the job set up last.
  bool done() const noexcept { return done_; }
  Status status() const noexcept { return status_; }
  const GpHyperparameters<D>& result() const noexcept { return result_; }
  /// The global expert, when want_global() asked for it and global_status() is Ok.
  bool global_wanted() const noexcept { return global_wanted_; }
  Status global_status() const noexcept { return global_status_; }
  const GlobalCache& global() const noexcept { return global_; }

 private:
  Status fit_two_starts(const GpHyperparameters<D>& cold_start,
                        const GpHyperparameters<D>& warm_start, const ExpertFitOptions& bounds,
                        GpHyperparameters<D>& result) noexcept {
    GpHyperparameters<D> cold = cold_start, warm = warm_start;
    fit_.set_prior(cold_start, bounds.log_prior_std);
    const bool cold_ok = fit_.fit(X_.data(), Y_.data(), n_, bounds, cold, solver_, x_, lower_,
                                  upper_, evaluations_) == Status::Ok;
    const double cold_value = cold_ok ? fit_.value() : std::numeric_limits<double>::infinity();
    const bool warm_ok = fit_.fit(X_.data(), Y_.data(), n_, bounds, warm, solver_, x_, lower_,
                                  upper_, evaluations_) == Status::Ok;
    if (!cold_ok && !warm_ok) return Status::OptimizerFailed;
    result = warm_ok && fit_.value() < cold_value ? warm : cold;
    return Status::Ok;
  }

  Eigen::Matrix<double, D, N> X_ = Eigen::Matrix<double, D, N>::Zero();
  Eigen::Matrix<double, R, N> Y_ = Eigen::Matrix<double, R, N>::Zero();
  int n_ = 0;
  int evaluations_ = 0;
  GpHyperparameters<D> cold_, warm_, result_;
  ExpertFitOptions bounds_;
  Status status_ = Status::Ok;
  bool done_ = false;
  bool global_wanted_ = false;
  bool global_only_ = false;
  GpHyperparameters<D> global_warm_, global_result_;
  ExpertFitOptions global_bounds_;
  Status global_status_ = Status::Ok;
  GlobalExpertBuilder<D, G, R, N> builder_;
  GlobalCache global_;
  ExactHyperFit<D, R, N> fit_;
  Lbfgsb<NOpt> solver_;
  Eigen::Matrix<double, NOpt, 1> x_, lower_, upper_;
};

}  // namespace ogpoe
