// Run-time-sized views over the L-BFGS-B workspace (lbfgsb/workspace.hpp): Eigen maps, which
// never allocate. Expressions on them must not be evaluated into temporaries (.eval(), products
// into new objects): a dynamic-size temporary would call malloc.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstring>

namespace ogpoe::lbfgsb_detail {

using Vec = Eigen::Map<Eigen::VectorXd>;
using ConstVec = Eigen::Map<const Eigen::VectorXd>;
using IntVec = Eigen::Map<Eigen::VectorXi>;
using Mat = Eigen::Map<Eigen::MatrixXd>;

/// a(i, j) = a(i + 1, j + 1) for i, j < k - 1 (the products of the pairs left after the oldest
/// is dropped), one memcpy per column: a destination column never overlaps the column it is
/// copied from. GCC 12 -O3 miscompiled the in-place nested loop (loop distribution into memcpy
/// calls; docs/lbfgsb.md), so the copies are written out instead of left to the optimiser.
inline void shift_up_left(Mat& a, int k) noexcept {
  for (int j = 0; j + 1 < k; ++j)
    std::memcpy(&a(0, j), &a(1, j + 1), sizeof(double) * static_cast<std::size_t>(k - 1));
}

}  // namespace ogpoe::lbfgsb_detail
