// Bare-metal image whose only work is predict() at both paper shapes: with -ffunction-sections
// and --gc-sections its .text is exactly the predict path (plus libm's exp/log and start-up code).
// The snapshots would be filled by the hand-off from the training core; here they stay zero.
#include "wcet_shapes.hpp"

namespace {
ogpoe::wcet::SarcosModel::Snapshot g_sarcos;
ogpoe::wcet::CtrModel::Snapshot g_ctr;
volatile double g_x[ogpoe::wcet::kSarcosD];
volatile double g_out[4];
}  // namespace

int main() {
  double x[ogpoe::wcet::kSarcosD];
  for (int d = 0; d < ogpoe::wcet::kSarcosD; ++d) x[d] = g_x[d];
  double mean[3] = {}, var[3] = {};
  const bool a = ogpoe::wcet::predict_sarcos(g_sarcos, x, mean, var);
  g_out[0] = mean[0] + var[0];
  const bool b = ogpoe::wcet::predict_ctr(g_ctr, x, mean, var);
  g_out[1] = mean[0] + var[0];
  return a && b ? 0 : 1;
}
