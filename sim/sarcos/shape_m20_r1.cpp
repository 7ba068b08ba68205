#include "ogpoe/shapes/21x20x1x200.hpp"  // precompiled in ogpoe::shapes
#include "shapes.hpp"

namespace sarcos {
StreamResult run_m20_r1(const DataSet& ds, const StreamOptions& o) {
  return run_stream<20, 1>(ds, o);
}
}  // namespace sarcos
