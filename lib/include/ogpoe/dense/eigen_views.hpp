// Views of Eigen objects (fixed-size matrices and their blocks) for the level-3 kernels.
#pragma once

#include <Eigen/Core>

#include "ogpoe/dense/level3.hpp"

namespace ogpoe::dense {

namespace detail {
/// Column stride of an Eigen object with direct access and unit inner stride. A row-major
/// object qualifies only with one row (Eigen stores 1 x N matrices row-major).
template <class Derived>
int column_stride(const Eigen::DenseBase<Derived>& m) noexcept {
  static_assert(static_cast<int>(Derived::InnerStrideAtCompileTime) == 1,
                "the kernels need unit inner stride");
  if constexpr (static_cast<bool>(Derived::IsRowMajor)) {
    return m.rows() == 1 ? 1 : -1;  // -1: rejected by every kernel
  } else {
    return static_cast<int>(m.derived().outerStride());
  }
}
}  // namespace detail

template <class Derived>
MatrixView view(Eigen::DenseBase<Derived>& m) noexcept {
  return {m.derived().data(), static_cast<int>(m.rows()), static_cast<int>(m.cols()),
          detail::column_stride(m)};
}
template <class Derived>
ConstMatrixView cview(const Eigen::DenseBase<Derived>& m) noexcept {
  return {m.derived().data(), static_cast<int>(m.rows()), static_cast<int>(m.cols()),
          detail::column_stride(m)};
}

/// Packing buffers inside the object that owns them; sized for every product it makes.
template <std::size_t LhsSize, std::size_t RhsSize>
struct PackStorage {
  alignas(kPackAlignment) double lhs[LhsSize];
  alignas(kPackAlignment) double rhs[RhsSize];
  PackBuffers buffers() noexcept { return {lhs, LhsSize, rhs, RhsSize}; }
};

}  // namespace ogpoe::dense
