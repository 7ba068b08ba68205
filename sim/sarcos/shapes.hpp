// The compile-time shapes the benchmark uses (one translation unit each, to keep builds parallel).
#pragma once

#include "sarcos_run.hpp"

namespace sarcos {

// OGPOE_SARCOS_SWEEP_SHAPES=OFF (CMake) builds only the paper's M = 50 (quick builds).
#ifdef OGPOE_SARCOS_NO_SWEEP_SHAPES
#define OGPOE_SARCOS_SHAPES(X) X(50, 1) X(50, 7)
#else
#define OGPOE_SARCOS_SHAPES(X) X(20, 1) X(30, 1) X(40, 1) X(50, 1) X(60, 1) X(70, 1) X(50, 7)
#endif
#define OGPOE_SARCOS_DECLARE(M, R) \
  StreamResult run_m##M##_r##R(const DataSet&, const StreamOptions&);
OGPOE_SARCOS_SHAPES(OGPOE_SARCOS_DECLARE)
#undef OGPOE_SARCOS_DECLARE

/// Dispatches to the built shape; false when (M, R) is not built in.
inline bool run_shape(int M, int R, const DataSet& ds, const StreamOptions& o, StreamResult& out) {
#define OGPOE_SARCOS_CASE(m, r)   \
  if (M == (m) && R == (r)) {     \
    out = run_m##m##_r##r(ds, o); \
    return true;                  \
  }
  OGPOE_SARCOS_SHAPES(OGPOE_SARCOS_CASE)
#undef OGPOE_SARCOS_CASE
  return false;
}

}  // namespace sarcos
