// The dense references of test_online_bound_vs_exact.cpp, compiled once
// (online_evidence_reference.cpp): the exact log evidence of the online model in long double, and
// a condition number. Dynamic size and independent of the shape, so that their eigen solvers (in
// long double and in double: most of that test's compile) are instantiated once, apart from it.
#pragma once

#include <Eigen/Core>

namespace ogpoe::test {

/// log Z_approx of p(f) t(f(Z_a)) p(y | f) for one output (test_online_bound_vs_exact.cpp has the
/// equation), in long double. K: the prior covariance of [f(Z_a); f(X)], (M + n) x (M + n), in
/// that order; Pa (M x M), Ha (M), Ca: the old posterior's pseudo-likelihood t(a); y (n): the
/// batch; sn2: the noise variance. `factorised` is false if I + S K S is not positive definite.
long double exact_online_log_evidence(const Eigen::MatrixXd& K, const Eigen::MatrixXd& Pa,
                                      const Eigen::VectorXd& Ha, double Ca,
                                      const Eigen::VectorXd& y, double sn2, bool& factorised);

/// lambda_max / max(lambda_min, 1e-300) of the symmetric matrix K, dense (double).
double symmetric_condition_number(const Eigen::MatrixXd& K);

}  // namespace ogpoe::test
