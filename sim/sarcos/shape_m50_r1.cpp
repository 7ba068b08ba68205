#include "shapes.hpp"

namespace sarcos {
StreamResult run_m50_r1(const DataSet& ds, const StreamOptions& o) {
  return run_stream<50, 1>(ds, o);
}
}  // namespace sarcos
