#include "ogpoe/shapes/21x60x1x200.hpp"  // precompiled in ogpoe::shapes
#include "shapes.hpp"

namespace sarcos {
StreamResult run_m60_r1(const DataSet& ds, const StreamOptions& o) {
  return run_stream<60, 1>(ds, o);
}
}  // namespace sarcos
