// ogpoe_runtime_latency: the RT loop's wake-up latency (actual - planned deadline) at a fixed
// period while the worker trains and publishes large snapshots, then Debian's cyclictest
// (rt-tests) at the same priority, period and CPU, and the two side by side:
// min / avg / p99 / max and the ratio loop / cyclictest. The two run one after the other (the
// same machine, the same settings), so neither disturbs the other.
//
//   ogpoe_runtime_latency [--duration-s 60] [--period-us 1000] [--priority 80] [--cpu 1]
//                         [--no-cyclictest] [--csv FILE]
//
// Timing numbers are what this machine measures; docs/runtime.md explains how to run this on a
// PREEMPT_RT PC (isolcpus, IRQ affinity, governor) and what to expect there.
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/realtime.hpp"
#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/runtime/rt_loop.hpp"
#include "ogpoe/runtime/worker.hpp"

namespace {

using namespace ogpoe::runtime;

// 128 KB snapshot: the order of a K ~ 100 expert model's prediction caches.
using BenchLearner = RlsLearner<6, 3, 16384>;
using BenchSnapshot = BenchLearner::Snapshot;

struct Stats {
  double min_us = 0, avg_us = 0, p99_us = 0, max_us = 0;
  std::uint64_t samples = 0;
  bool ok = false;
};

// Follows a slow sinusoid near home and predicts the tip at the commanded configuration.
class BenchApp final : public Application<BenchSnapshot> {
 public:
  void step(const StepInput<BenchSnapshot>& in, StepOutput& out) noexcept override {
    const double t = static_cast<double>(in.tick) * 1e-3;
    for (int j = 0; j < 6; ++j) {
      const double amp = j < 3 ? 2e-3 : 0.05;
      const double goal = amp * std::sin(2.0 * 3.14159265358979 * 0.2 * t + 0.7 * j);
      const double max_step = 0.5 * (j < 3 ? 0.05 : 1.0) * 1e-3;
      const double d = goal - out.command.position[j];
      out.command.position[j] += d > max_step ? max_step : (d < -max_step ? -max_step : d);
    }
    out.has_prediction =
        in.model != nullptr && in.model->predict(out.command.position, out.mean, out.variance);
  }
};

RuntimeConfig bench_config(std::uint32_t period_us, int priority, int cpu) {
  RuntimeConfig c;
  c.period_us = period_us;
  c.rt_priority = priority;
  c.rt_cpu = cpu;
  c.n_init = 20;
  c.n_new = 2;  // a publish of 128 KB every 2 tracker frames: the worker stays busy
  c.joints = 6;
  for (int j = 0; j < 6; ++j) {
    c.min_position[j] = j < 3 ? -0.05 : -1.0;
    c.max_position[j] = j < 3 ? 0.05 : 1.0;
    c.max_rate[j] = j < 3 ? 0.05 : 1.0;
  }
  c.init_dwell_ms = 2;
  c.init_translation_amplitude_mm = 0.5;
  c.init_rotation_amplitude_deg = 1.0;
  c.tracker_stale_ms = 100000;  // a latency benchmark must not stop on a hypervisor stall
  c.joint_stale_ms = 100000;
  c.init_timeout_ms = 100000;
  return c;
}

Stats from_histogram(const DurationHistogram& h, const StageCounter& c) {
  Stats s;
  s.samples = c.count();
  if (s.samples == 0) return s;
  s.min_us = static_cast<double>(c.min_ns()) / 1000.0;
  s.avg_us = c.mean_ns() / 1000.0;
  s.p99_us = static_cast<double>(h.quantile_us(0.99));
  s.max_us = static_cast<double>(c.max_ns()) / 1000.0;
  s.ok = true;
  return s;
}

// cyclictest -h histogram file: "<us> <count>" lines, '#' summary lines.
Stats parse_cyclictest(const std::string& hist_path, std::uint64_t& overflows) {
  Stats s;
  std::ifstream f(hist_path);
  std::string line;
  std::vector<std::uint64_t> bins;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      unsigned long long v = 0;
      if (std::sscanf(line.c_str(), "# Min Latencies: %llu", &v) == 1)
        s.min_us = static_cast<double>(v);
      if (std::sscanf(line.c_str(), "# Avg Latencies: %llu", &v) == 1)
        s.avg_us = static_cast<double>(v);
      if (std::sscanf(line.c_str(), "# Max Latencies: %llu", &v) == 1)
        s.max_us = static_cast<double>(v);
      if (std::sscanf(line.c_str(), "# Histogram Overflows: %llu", &v) == 1) overflows = v;
      continue;
    }
    unsigned long long us = 0;
    unsigned long long n = 0;
    if (std::sscanf(line.c_str(), "%llu %llu", &us, &n) == 2) {
      if (bins.size() <= us) bins.resize(us + 1, 0);
      bins[us] += n;
    }
  }
  std::uint64_t total = overflows;
  for (std::uint64_t b : bins) total += b;
  if (total == 0) return s;
  const auto rank = static_cast<std::uint64_t>(0.99 * static_cast<double>(total - 1));
  std::uint64_t seen = 0;
  s.p99_us = static_cast<double>(bins.size());  // in the overflow bin unless found below
  for (std::size_t us = 0; us < bins.size(); ++us) {
    seen += bins[us];
    if (seen > rank) {
      s.p99_us = static_cast<double>(us);
      break;
    }
  }
  s.samples = total;
  s.ok = true;
  return s;
}

void print_row(const char* name, const Stats& s) {
  if (!s.ok) {
    std::printf("%-22s %10s\n", name, "n/a");
    return;
  }
  std::printf("%-22s %10.1f %10.1f %10.1f %10.1f %12llu\n", name, s.min_us, s.avg_us, s.p99_us,
              s.max_us, static_cast<unsigned long long>(s.samples));
}

double ratio(double a, double b) {
  return b > 0 ? a / b : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 60.0;
  std::uint32_t period_us = 1000;
  int priority = 80;
  int cpu = 1;
  bool run_cyclictest = true;
  std::string csv;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--duration-s" && has_value) {
      duration_s = std::atof(argv[++i]);
    } else if (a == "--period-us" && has_value) {
      period_us = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    } else if (a == "--priority" && has_value) {
      priority = std::atoi(argv[++i]);
    } else if (a == "--cpu" && has_value) {
      cpu = std::atoi(argv[++i]);
    } else if (a == "--no-cyclictest") {
      run_cyclictest = false;
    } else if (a == "--csv" && has_value) {
      csv = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: %s [--duration-s 60] [--period-us 1000] [--priority 80] [--cpu 1] "
                   "[--no-cyclictest] [--csv FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  if (!(duration_s > 0) || period_us < 50 || priority < 1 || priority > 99) {
    std::fprintf(stderr, "bad arguments\n");
    return 2;
  }
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu >= ncpu) cpu = static_cast<int>(ncpu) - 1;
  const auto ticks = static_cast<std::uint64_t>(duration_s * 1e6 / period_us);

  utsname u{};
  uname(&u);
  std::printf("machine: %s %s %s, %ld CPUs\n", u.sysname, u.release, u.version, ncpu);
  std::printf("settings: period %u us, SCHED_FIFO priority %d, CPU %d, %.1f s per run\n", period_us,
              priority, cpu, duration_s);

  // ---- the ogpoe loop, the worker training concurrently ----
  RtSetupReport proc{};
  lock_process_memory(proc);
  RuntimeConfig cfg = bench_config(period_us, priority, cpu);
  MonotonicClock clock;
  const double home[8] = {};
  LoopbackPlant plant(clock, 6, home);
  static BenchLearner learner;  // large: not on the stack
  BenchApp app;
  static RuntimeStatus status;
  static SampleRing samples;
  static SnapshotBuffer<BenchSnapshot> snapshots;
  static TelemetryRing telemetry;
  MonotonicClock worker_clock;
  WorkerConfig wc;
  wc.n_init = cfg.n_init;
  wc.n_new = cfg.n_new;
  wc.checkpoint_period_s = 0;
  TrainingWorker<BenchLearner> worker(learner, samples, snapshots, status, worker_clock, wc);
  std::atomic<bool> stop{false};
  std::thread trainer([&] {
    RtSetupReport r{};
    configure_this_thread(thread_spec(ThreadId::Trainer), thread_spec(ThreadId::Trainer).priority,
                          cpu == 0 ? 1 : 0, r);
    worker.run(stop);
  });
  std::thread logger([&] {
    TelemetryRecord rec;
    while (!stop.load()) {
      while (telemetry.pop(rec)) {
      }
      timespec ts{0, 2000000};
      nanosleep(&ts, nullptr);
    }
  });
  struct Ctx {
    RuntimeConfig* cfg;
    RtLoop<BenchLearner>::Parts parts;
    std::uint64_t ticks;
    RtSetupReport report;
  };
  std::atomic<bool> no_signal{false};
  Ctx ctx{&cfg,
          RtLoop<BenchLearner>::Parts{clock, plant, app, samples, snapshots, status, &telemetry,
                                      &no_signal},
          ticks, RtSetupReport{}};
  pthread_t rt{};
  const auto body = [](void* p) -> void* {
    auto* c = static_cast<Ctx*>(p);
    configure_this_thread(thread_spec(ThreadId::RtLoop), c->cfg->rt_priority, c->cfg->rt_cpu,
                          c->report);
    RtLoop<BenchLearner> loop(c->parts, *c->cfg);
    loop.run(c->ticks);
    return nullptr;
  };
  if (spawn_thread(thread_spec(ThreadId::RtLoop), body, &ctx, rt) != 0) {
    std::fprintf(stderr, "cannot start the RT thread\n");
    return 1;
  }
  pthread_join(rt, nullptr);
  stop.store(true);
  trainer.join();
  logger.join();
  std::printf("realtime: mlockall %s, SCHED_FIFO %s, pinned %s%s%s\n",
              proc.locked ? "ok" : "FAILED", ctx.report.fifo ? "ok" : "FAILED",
              ctx.report.pinned ? "ok" : "FAILED", ctx.report.ok && proc.ok ? "" : "\n  ",
              ctx.report.ok ? proc.text : ctx.report.text);
  const Stats loop = from_histogram(status.timing[Stage::WakeLatency].histogram(),
                                    status.timing[Stage::WakeLatency]);
  std::printf("loop: %llu cycles, %llu overruns (missed periods skipped), cycle max %.1f us\n",
              static_cast<unsigned long long>(status.ticks.load()),
              static_cast<unsigned long long>(status.overruns.load()),
              static_cast<double>(status.timing[Stage::Cycle].max_ns()) / 1000.0);
  std::printf(
      "worker: %llu batches, %llu publishes of %zu KB snapshots, %llu superseded, "
      "%llu acquired by the RT loop, %llu training failures, max train+export %.1f us\n",
      static_cast<unsigned long long>(status.batches.load()),
      static_cast<unsigned long long>(snapshots.published()), sizeof(BenchSnapshot) / 1024,
      static_cast<unsigned long long>(snapshots.superseded()),
      static_cast<unsigned long long>(snapshots.acquired()),
      static_cast<unsigned long long>(status.train_failures.load()),
      static_cast<double>(status.max_train_ns.load()) / 1000.0);
  std::printf("missed publishes: %llu (every trained batch was published: %s)\n",
              static_cast<unsigned long long>(status.batches.load() - snapshots.published()),
              status.batches.load() == snapshots.published() ? "yes" : "NO");

  // ---- cyclictest, same priority / period / CPU ----
  Stats ct;
  if (run_cyclictest) {
    char hist[] = "/tmp/ogpoe-cyclictest-XXXXXX";
    const int fd = mkstemp(hist);
    if (fd >= 0) close(fd);
    std::ostringstream cmd;
    cmd << "cyclictest -m -q -p " << priority << " -i " << period_us << " -a " << cpu << " -t 1 -D "
        << static_cast<long>(std::ceil(duration_s)) << " -h 20000 --histfile=" << hist
        << " > /dev/null 2>&1";
    const int rc = std::system(cmd.str().c_str());
    if (rc != 0) {
      std::printf("cyclictest: failed (exit %d): install rt-tests (scripts/deps/runtime.txt)\n",
                  rc);
    } else {
      std::uint64_t overflows = 0;
      ct = parse_cyclictest(hist, overflows);
      if (overflows > 0)
        std::printf("cyclictest: %llu samples above 20 ms\n",
                    static_cast<unsigned long long>(overflows));
    }
    unlink(hist);
  }

  std::printf("\nwake-up latency [us]       min        avg        p99        max      samples\n");
  print_row("ogpoe RT loop", loop);
  print_row("cyclictest", ct);
  if (loop.ok && ct.ok) {
    std::printf("%-22s %10.2f %10.2f %10.2f %10.2f\n", "ratio loop/cyclictest",
                ratio(loop.min_us, ct.min_us), ratio(loop.avg_us, ct.avg_us),
                ratio(loop.p99_us, ct.p99_us), ratio(loop.max_us, ct.max_us));
    std::printf("target (issue 7): p99 and max ratio <= 1.2 -> p99 %s, max %s\n",
                ratio(loop.p99_us, ct.p99_us) <= 1.2 ? "met" : "NOT met",
                ratio(loop.max_us, ct.max_us) <= 1.2 ? "met" : "NOT met");
  }
  if (!csv.empty()) {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    if (f != nullptr) {
      std::fprintf(f, "bin_lower_us,ogpoe_count\n");
      const DurationHistogram& h = status.timing[Stage::WakeLatency].histogram();
      for (std::size_t b = 0; b < DurationHistogram::kBins; ++b)
        if (h.bin(b) != 0)
          std::fprintf(f, "%lld,%u\n", static_cast<long long>(DurationHistogram::bin_lower_us(b)),
                       h.bin(b));
      std::fclose(f);
    }
  }
  return 0;
}
