// Offline exact GP baseline (SE-ARD kernel, GPML eq. 2.25-2.30) on a random training subset, with
// hyperparameters fitted by the project's L-BFGS-B on the exact log marginal likelihood
// (GPML eq. 5.8-5.9). Offline benchmark code: Eigen dynamic matrices, the heap is fine here.
#pragma once

#include <Eigen/Dense>

namespace sarcos {

struct ExactGpFit {
  Eigen::VectorXd log_ell;  ///< D log lengthscales
  double log_sf2 = 0.0, log_sn2 = -4.0;
  double nlml = 0.0;  ///< negative log marginal likelihood at the fit (nats)
  int evaluations = 0;
  double fit_seconds = 0.0;
};

/// Fits the hyperparameters on (X: n x D, y: n) by L-BFGS-B from `start` (the starting point is
/// also used when max_evaluations <= 1).
ExactGpFit fit_exact_gp(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const ExactGpFit& start,
                        int max_evaluations);

/// Posterior means at Xs (m x D) given training (X, Y: n x R, one kernel for every column).
Eigen::MatrixXd predict_exact_gp(const ExactGpFit& h, const Eigen::MatrixXd& X,
                                 const Eigen::MatrixXd& Y, const Eigen::MatrixXd& Xs);

}  // namespace sarcos
