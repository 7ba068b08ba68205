// Callgrind probe: `ogpoe_wcet_probe <predict_sarcos|predict_ctr|bound_sarcos> <calls>` builds
// the deterministic fixture (uncounted), then calls the named entry point <calls> times. Run it
// under valgrind --tool=callgrind --collect-atstart=no --toggle-collect=<entry point>
// (test_callgrind.cpp does): the collected instructions / calls are the per-call count.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "wcet_shapes.hpp"

namespace {

using namespace ogpoe::wcet;

SarcosModel g_sarcos;
CtrModel g_ctr;
SarcosModel::Snapshot g_sarcos_snap;
CtrModel::Snapshot g_ctr_snap;
SarcosBound g_bound;
SarcosBound::Gradient g_grad;
double g_queries[kSarcosD * 64];

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s predict_sarcos|predict_ctr|bound_sarcos <calls>\n", argv[0]);
    return 2;
  }
  const int calls = std::atoi(argv[2]);
  // Few fixture iterations: the counted functions' costs do not depend on how well the experts
  // are fitted, and the probe runs under valgrind.
  constexpr int kFixtureIterations = 2;
  double sink = 0.0;
  double mean[3], var[3];
  if (std::strcmp(argv[1], "predict_sarcos") == 0) {
    if (build_sarcos_model(g_sarcos, kFixtureIterations) != ogpoe::Status::Ok) return 1;
    g_sarcos.export_snapshot(g_sarcos_snap);
    sarcos_queries(g_queries, 64);
    for (int i = 0; i < calls; ++i) {
      if (!predict_sarcos(g_sarcos_snap, g_queries + (i % 64) * kSarcosD, mean, var)) return 1;
      sink += mean[0] + var[0];
    }
  } else if (std::strcmp(argv[1], "predict_ctr") == 0) {
    if (build_ctr_model(g_ctr, kFixtureIterations) != ogpoe::Status::Ok) return 1;
    g_ctr.export_snapshot(g_ctr_snap);
    ctr_queries(g_queries, 64);
    for (int i = 0; i < calls; ++i) {
      if (!predict_ctr(g_ctr_snap, g_queries + (i % 64) * kCtrD, mean, var)) return 1;
      sink += mean[0] + var[0];
    }
  } else if (std::strcmp(argv[1], "bound_sarcos") == 0) {
    if (build_sarcos_model(g_sarcos, kFixtureIterations) != ogpoe::Status::Ok) return 1;
    if (prepare_online_bound(g_sarcos, g_bound) != ogpoe::Status::Ok) return 1;
    const SarcosExpert& e = g_sarcos.expert(0);
    for (int i = 0; i < calls; ++i) {
      double F = 0.0;
      if (!evaluate_bound_sarcos(g_bound, e.hyper, e.Z, 1e-6, F, &g_grad)) return 1;
      sink += F;
    }
  } else {
    std::fprintf(stderr, "unknown entry point %s\n", argv[1]);
    return 2;
  }
  std::printf("%s calls=%d checksum=%.17g\n", argv[1], calls, sink);
  return std::isfinite(sink) ? 0 : 1;
}
