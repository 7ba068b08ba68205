// L-BFGS-B: limited-memory quasi-Newton minimisation subject to bounds l <= x <= u.
// Byrd, Lu, Nocedal & Zhu (1995), "A limited memory algorithm for bound constrained
// optimization", SIAM J. Sci. Comput. 16(5) (BLNZ95), with the subspace correction of Morales &
// Nocedal (2011), ACM TOMS 38(1) — the algorithm of the reference Fortran code v3.0. See
// docs/lbfgsb.md for the equations and the comparison with SciPy.
//
// Capacity is compile time: the whole workspace (2 N Memory + 12 N + 10 Memory^2 + 12 Memory
// doubles and 7 N ints) lives inside the object, so minimize() never allocates, throws or calls
// the OS. Construct once, minimise many times. At N = 1073, Memory = 10 the object is about
// 314 kB: place it in static storage or in a long-lived owner, not on a small stack. The
// algorithm itself is compiled once for every size (lib/src/lbfgsb/minimize.cpp, ogpoe::lbfgsb);
// this class only holds its arrays.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "ogpoe/lbfgsb/options.hpp"
#include "ogpoe/lbfgsb/workspace.hpp"

namespace ogpoe {

template <int N, int Memory = 10>
class Lbfgsb {
  static_assert(N >= 1, "Lbfgsb needs at least one variable");
  static_assert(Memory >= 1, "Lbfgsb needs at least one correction pair");

 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Minimises objective(x, gradient) -> f over lower <= x <= upper (+-infinity: unbounded;
  /// lower == upper: fixed). x is projected into the box first; on return it holds the best point
  /// found (the last iterate, or a better line-search trial when stopped inside a line search) and
  /// `f` its value. The objective is called as `double f = objective(x, gradient)`.
  template <class Objective>
  LbfgsbResult minimize(Objective& objective, Vector& x, const Vector& lower, const Vector& upper,
                        const LbfgsbOptions& options = {}) noexcept {
    const ObjectiveRef ref{&call_objective<Objective>,
                           const_cast<void*>(static_cast<const void*>(&objective))};
    return minimize(ref, x, lower, upper, options);
  }

  /// The objective as a function pointer and its object: the algorithm is compiled once
  /// (ogpoe::lbfgsb) instead of once per size and objective type; one indirect call per
  /// evaluation is noise against any objective worth minimising.
  struct ObjectiveRef {
    double (*call)(void* self, const Vector& x, Vector& gradient);
    void* self;
  };
  LbfgsbResult minimize(const ObjectiveRef& objective, Vector& x, const Vector& lower,
                        const Vector& upper, const LbfgsbOptions& options = {}) noexcept {
    Call call{&objective, &x, &g_};
    return lbfgsb_detail::minimize(workspace(), &evaluate, &call, x.data(), g_.data(), lower.data(),
                                   upper.data(), options);
  }

 private:
  struct Call {
    const ObjectiveRef* objective;
    Vector* x;
    Vector* g;
  };
  static double evaluate(void* context) {
    const Call& c = *static_cast<const Call*>(context);
    return c.objective->call(c.objective->self, *c.x, *c.g);
  }
  template <class Objective>
  static double call_objective(void* self, const Vector& x, Vector& gradient) {
    return (*static_cast<Objective*>(self))(x, gradient);
  }
  lbfgsb_detail::Workspace workspace() noexcept {
    return lbfgsb_detail::Workspace{N, Memory, ws_, wy_, square_, wn_, small_, vectors_, ints_};
  }

  static constexpr std::size_t kN = N;
  static constexpr std::size_t kM = Memory;
  static constexpr auto kVectorStride = static_cast<std::size_t>(lbfgsb_detail::vector_stride(N));
  static constexpr auto kSmallStride =
      static_cast<std::size_t>(lbfgsb_detail::small_stride(Memory));
  Vector g_;  // gradient at x: the objective writes it
  alignas(64) double ws_[kN * kM];
  alignas(64) double wy_[kN * kM];
  alignas(64) double square_[6 * kM * kM];
  alignas(64) double wn_[4 * kM * kM];
  alignas(64) double small_[6 * kSmallStride];
  alignas(64) double vectors_[11 * kVectorStride];
  int ints_[7 * kN];
};

}  // namespace ogpoe
