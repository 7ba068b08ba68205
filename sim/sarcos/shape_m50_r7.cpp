#include "ogpoe/shapes/21x50x7x200.hpp"  // precompiled in ogpoe::shapes
#include "shapes.hpp"

namespace sarcos {
StreamResult run_m50_r7(const DataSet& ds, const StreamOptions& o) {
  return run_stream<50, 7>(ds, o);
}
}  // namespace sarcos
