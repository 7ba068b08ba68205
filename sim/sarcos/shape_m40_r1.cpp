#include "ogpoe/shapes/21x40x1x200.hpp"  // precompiled in ogpoe::shapes
#include "shapes.hpp"

namespace sarcos {
StreamResult run_m40_r1(const DataSet& ds, const StreamOptions& o) {
  return run_stream<40, 1>(ds, o);
}
}  // namespace sarcos
