// L-BFGS-B's options, status and result (ogpoe/lbfgsb.hpp): shared by the sized front end and the
// core compiled once in ogpoe::lbfgsb.
#pragma once

namespace ogpoe {

/// Stopping rules and limits. Defaults are those of SciPy's L-BFGS-B driver.
struct LbfgsbOptions {
  int max_iterations = 200;   ///< completed iterations (accepted line searches)
  int max_evaluations = 500;  ///< objective calls, never exceeded (counts the initial one)
  double pgtol = 1e-5;        ///< stop when ||proj g||_inf <= pgtol
  double factr = 1e7;         ///< stop when the relative reduction of f <= factr * eps
  int max_linesearch = 20;    ///< objective calls per line search
};

enum class LbfgsbStatus {
  Converged,         ///< projected-gradient or relative-reduction test satisfied
  MaxIterations,     ///< options.max_iterations iterations done
  MaxEvaluations,    ///< a further evaluation would exceed options.max_evaluations
  LineSearchFailed,  ///< no acceptable step even along steepest descent with fresh memory
  NonFinite,         ///< the objective returned NaN/Inf (value or gradient), or x0 is not finite
  InvalidBounds,     ///< lower > upper (or NaN, or an infinite box); nothing was evaluated
};

struct LbfgsbResult {
  LbfgsbStatus status;
  int iterations;
  int evaluations;
  double f;
  double projected_gradient_norm;
};

constexpr const char* to_string(LbfgsbStatus s) noexcept {
  switch (s) {
    case LbfgsbStatus::Converged:
      return "converged";
    case LbfgsbStatus::MaxIterations:
      return "max iterations";
    case LbfgsbStatus::MaxEvaluations:
      return "max evaluations";
    case LbfgsbStatus::LineSearchFailed:
      return "line search failed";
    case LbfgsbStatus::NonFinite:
      return "non-finite objective";
    case LbfgsbStatus::InvalidBounds:
      return "invalid bounds";
  }
  return "unknown";
}

}  // namespace ogpoe
