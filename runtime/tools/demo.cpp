// ogpoe_runtime_demo --config FILE [--lockstep] [--ticks N]: the runtime on the loopback plant
// (runtime/include/ogpoe/runtime/loopback_plant.hpp) with the RLS reference learner, configured
// from a file. Real time by default (stop with Ctrl-C or `ogpoe_opview stop`); --lockstep runs
// the same loop in simulated time. Prints the final state, reason and counters.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/operator_link.hpp"
#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/runtime/runtime.hpp"

namespace {

using namespace ogpoe::runtime;
using Learner = RlsLearner<6, 3>;
using Snap = Learner::Snapshot;

// Slow Lissajous motion around home at half the rate limit, predicting the tip.
class DemoApp final : public Application<Snap> {
 public:
  explicit DemoApp(const RuntimeConfig& c) : cfg_(c) {}
  void step(const StepInput<Snap>& in, StepOutput& out) noexcept override {
    const double t = static_cast<double>(n_++) * static_cast<double>(cfg_.period_us) * 1e-6;
    for (int j = 0; j < cfg_.joints; ++j) {
      const double span = 0.4 * (cfg_.max_position[j] - cfg_.min_position[j]) * 0.1;
      const double goal = cfg_.home[j] + span * std::sin(0.3 * t * (1.0 + 0.2 * j));
      const double max_step = 0.5 * cfg_.max_rate[j] * static_cast<double>(cfg_.period_us) * 1e-6;
      const double d = goal - out.command.position[j];
      out.command.position[j] += d > max_step ? max_step : (d < -max_step ? -max_step : d);
    }
    out.has_prediction =
        in.model != nullptr && in.model->predict(out.command.position, out.mean, out.variance);
  }

 private:
  RuntimeConfig cfg_;
  std::uint64_t n_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  bool lockstep = false;
  std::uint64_t ticks = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      config_path = argv[++i];
    } else if (std::strcmp(argv[i], "--lockstep") == 0) {
      lockstep = true;
    } else if (std::strcmp(argv[i], "--ticks") == 0 && i + 1 < argc) {
      ticks = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: %s --config FILE [--lockstep] [--ticks N]\n", argv[0]);
      return 2;
    }
  }
  RuntimeConfig cfg;
  if (!config_path.empty()) {
    ConfigError e;
    if (!load_config_file(config_path, cfg, e)) {
      std::fprintf(stderr, "%s: %s\n", config_path.c_str(), e.message.c_str());
      return 2;
    }
  }
  if (cfg.joints != 6) {
    std::fprintf(stderr, "the demo plant has 6 joints (joints = %d)\n", cfg.joints);
    return 2;
  }
  if (lockstep && ticks == 0) ticks = 60000;
  static Learner learner;
  DemoApp app(cfg);
  SimulatedClock sim(0);
  MonotonicClock wall;
  LoopClock& clock = lockstep ? static_cast<LoopClock&>(sim) : static_cast<LoopClock&>(wall);
  LoopbackPlant plant(clock, 6, cfg.home);
  Runtime<Learner> rt(cfg, learner, plant, app);
  std::string err;
  if (!rt.init(err)) {
    std::fprintf(stderr, "init: %s\n", err.c_str());
    return 1;
  }
  int rc = 0;
  if (lockstep) {
    rt.run_lockstep(sim, ticks);
  } else {
    std::fprintf(
        stderr, "running; stop with Ctrl-C or: ogpoe_opview --socket %s stop\n",
        cfg.operator_socket.empty() ? "(no operator_socket)" : cfg.operator_socket.c_str());
    rc = rt.run_realtime(ticks, true);
  }
  std::fputs(format_status(rt.status()).c_str(), stdout);
  return rc;
}
