// ogpoe_runtime_latency: the RT loop's wake-up latency (actual - planned deadline) at a fixed
// period while the worker trains and publishes large snapshots, then Debian's cyclictest
// (rt-tests) at the same priority, period and CPU, and the two side by side:
// min / avg / p99 / max and the ratio loop / cyclictest. They alternate in rounds (loop, then
// cyclictest, `--rounds` times, each for duration/rounds), so neither disturbs the other and a
// change of machine load affects both alike.
//
//   ogpoe_runtime_latency [--duration-s 60] [--period-us 1000] [--priority 80] [--cpu 1]
//                         [--rounds 6] [--no-cyclictest] [--csv FILE]
//
// Timing numbers are what this machine measures; docs/runtime.md explains how to run this on a
// PREEMPT_RT PC (isolcpus, IRQ affinity, governor) and what to expect there.
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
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

// Latency samples of several rounds merged at 1 us resolution (the loop's histogram is coarser
// above 1 ms: its bins are merged at their lower edge).
struct Merged {
  std::vector<std::uint64_t> at_us = std::vector<std::uint64_t>(70000, 0);
  std::uint64_t n = 0;
  double sum_us = 0, min_us = 1e300, max_us = 0;
  void add_bin(std::size_t us, std::uint64_t count) {
    at_us[us < at_us.size() ? us : at_us.size() - 1] += count;
  }
  void add_extremes(double mn, double mx, double sum, std::uint64_t count) {
    if (count == 0) return;
    min_us = std::min(min_us, mn);
    max_us = std::max(max_us, mx);
    sum_us += sum;
    n += count;
  }
  Stats stats() const {
    Stats s;
    std::uint64_t total = 0;
    for (std::uint64_t c : at_us) total += c;
    if (total == 0 || n == 0) return s;
    const auto rank = static_cast<std::uint64_t>(0.99 * static_cast<double>(total - 1));
    std::uint64_t seen = 0;
    for (std::size_t us = 0; us < at_us.size(); ++us) {
      seen += at_us[us];
      if (seen > rank) {
        s.p99_us = static_cast<double>(us);
        break;
      }
    }
    s.min_us = min_us;
    s.max_us = max_us;
    s.avg_us = sum_us / static_cast<double>(n);
    s.samples = total;
    s.ok = true;
    return s;
  }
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

struct LoopTotals {
  std::uint64_t cycles = 0, overruns = 0, batches = 0, published = 0, superseded = 0, acquired = 0,
                train_failures = 0;
  double cycle_max_us = 0, train_max_us = 0;
  RtSetupReport report{};
};

// One round: a fresh runtime (plant, learner, worker, rings) whose RT loop runs `ticks` cycles on
// its SCHED_FIFO thread while the worker trains on the other CPU.
void run_loop_round(const RuntimeConfig& cfg, std::uint64_t ticks, int worker_cpu, Merged& lat,
                    LoopTotals& tot) {
  MonotonicClock clock;
  const double home[8] = {};
  LoopbackPlant plant(clock, 6, home);
  auto learner = std::make_unique<BenchLearner>();
  BenchApp app;
  auto status = std::make_unique<RuntimeStatus>();
  auto samples = std::make_unique<SampleRing>();
  auto snapshots = std::make_unique<SnapshotBuffer<BenchSnapshot>>();
  auto telemetry = std::make_unique<TelemetryRing>();
  MonotonicClock worker_clock;
  WorkerConfig wc;
  wc.n_init = cfg.n_init;
  wc.n_new = cfg.n_new;
  wc.checkpoint_period_s = 0;
  TrainingWorker<BenchLearner> worker(*learner, *samples, *snapshots, *status, worker_clock, wc);
  std::atomic<bool> stop{false};
  std::thread trainer([&] {
    RtSetupReport r{};
    configure_this_thread(thread_spec(ThreadId::Trainer), thread_spec(ThreadId::Trainer).priority,
                          worker_cpu, r);
    worker.run(stop);
  });
  std::thread logger([&] {
    TelemetryRecord rec;
    while (!stop.load()) {
      while (telemetry->pop(rec)) {
      }
      timespec ts{0, 2000000};
      nanosleep(&ts, nullptr);
    }
  });
  struct Ctx {
    const RuntimeConfig* cfg;
    RtLoop<BenchLearner>::Parts parts;
    std::uint64_t ticks;
    RtSetupReport report;
  };
  std::atomic<bool> no_signal{false};
  Ctx ctx{&cfg,
          RtLoop<BenchLearner>::Parts{clock, plant, app, *samples, *snapshots, *status,
                                      telemetry.get(), &no_signal},
          ticks, RtSetupReport{}};
  const auto body = [](void* p) -> void* {
    auto* c = static_cast<Ctx*>(p);
    configure_this_thread(thread_spec(ThreadId::RtLoop), c->cfg->rt_priority, c->cfg->rt_cpu,
                          c->report);
    RtLoop<BenchLearner> loop(c->parts, *c->cfg);
    loop.run(c->ticks);
    return nullptr;
  };
  pthread_t rt{};
  if (spawn_thread(thread_spec(ThreadId::RtLoop), body, &ctx, rt) == 0) pthread_join(rt, nullptr);
  stop.store(true);
  trainer.join();
  logger.join();
  const StageCounter& w = status->timing[Stage::WakeLatency];
  const DurationHistogram& h = w.histogram();
  for (std::size_t b = 0; b < DurationHistogram::kBins; ++b)
    if (h.bin(b) != 0)
      lat.add_bin(static_cast<std::size_t>(DurationHistogram::bin_lower_us(b)), h.bin(b));
  lat.add_extremes(static_cast<double>(w.min_ns()) / 1000.0,
                   static_cast<double>(w.max_ns()) / 1000.0,
                   static_cast<double>(w.sum_ns()) / 1000.0, w.count());
  tot.cycles += status->ticks.load();
  tot.overruns += status->overruns.load();
  tot.batches += status->batches.load();
  tot.published += snapshots->published();
  tot.superseded += snapshots->superseded();
  tot.acquired += snapshots->acquired();
  tot.train_failures += status->train_failures.load();
  tot.cycle_max_us = std::max(tot.cycle_max_us,
                              static_cast<double>(status->timing[Stage::Cycle].max_ns()) / 1000.0);
  tot.train_max_us =
      std::max(tot.train_max_us, static_cast<double>(status->max_train_ns.load()) / 1000.0);
  tot.report = ctx.report;
}

// One cyclictest round; its -h histogram ("<us> <count>" lines, '#' summary lines) is merged.
bool run_cyclictest_round(int priority, std::uint32_t period_us, int cpu, long seconds, Merged& lat,
                          std::uint64_t& overflows) {
  char hist[] = "/tmp/ogpoe-cyclictest-XXXXXX";
  const int fd = mkstemp(hist);
  if (fd < 0) return false;
  close(fd);
  std::ostringstream cmd;
  cmd << "cyclictest -m -q -p " << priority << " -i " << period_us << " -a " << cpu << " -t 1 -D "
      << seconds << " -h 20000 --histfile=" << hist << " > /dev/null 2>&1";
  const int rc = std::system(cmd.str().c_str());
  bool ok = rc == 0;
  if (ok) {
    std::ifstream f(hist);
    std::string line;
    double mn = 0, avg = 0, mx = 0;
    std::uint64_t count = 0, over = 0;
    while (std::getline(f, line)) {
      unsigned long long a = 0;
      unsigned long long b = 0;
      if (line.empty()) continue;
      if (line[0] == '#') {
        if (std::sscanf(line.c_str(), "# Min Latencies: %llu", &a) == 1)
          mn = static_cast<double>(a);
        if (std::sscanf(line.c_str(), "# Avg Latencies: %llu", &a) == 1)
          avg = static_cast<double>(a);
        if (std::sscanf(line.c_str(), "# Max Latencies: %llu", &a) == 1)
          mx = static_cast<double>(a);
        if (std::sscanf(line.c_str(), "# Histogram Overflows: %llu", &a) == 1) over = a;
        continue;
      }
      if (std::sscanf(line.c_str(), "%llu %llu", &a, &b) == 2) {
        lat.add_bin(static_cast<std::size_t>(a), b);
        count += b;
      }
    }
    lat.add_bin(lat.at_us.size() - 1, over);  // above 20 ms
    overflows += over;
    lat.add_extremes(mn, mx, avg * static_cast<double>(count + over), count + over);
    ok = count + over > 0;
  }
  unlink(hist);
  return ok;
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
  int rounds = 6;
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
    } else if (a == "--rounds" && has_value) {
      rounds = std::atoi(argv[++i]);
    } else if (a == "--no-cyclictest") {
      run_cyclictest = false;
    } else if (a == "--csv" && has_value) {
      csv = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: %s [--duration-s 60] [--period-us 1000] [--priority 80] [--cpu 1] "
                   "[--rounds 6] [--no-cyclictest] [--csv FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  if (!(duration_s > 0) || period_us < 50 || priority < 1 || priority > 99 || rounds < 1) {
    std::fprintf(stderr, "bad arguments\n");
    return 2;
  }
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu >= ncpu) cpu = static_cast<int>(ncpu) - 1;

  utsname u{};
  uname(&u);
  std::printf("machine: %s %s %s, %ld CPUs\n", u.sysname, u.release, u.version, ncpu);
  std::printf(
      "settings: period %u us, SCHED_FIFO priority %d, CPU %d, %.1f s each for the loop "
      "and cyclictest, interleaved in %d rounds\n",
      period_us, priority, cpu, duration_s, rounds);

  // ---- interleaved rounds: the loop (worker training), then cyclictest, same settings ----
  RtSetupReport proc{};
  lock_process_memory(proc);
  // Hold /dev/cpu_dma_latency = 0 during the loop's rounds as cyclictest does during its own
  // (released before each cyclictest round, which then takes its own request).
  const auto dma_request = [&proc] { return request_cpu_dma_latency(0, proc); };
  const RuntimeConfig cfg = bench_config(period_us, priority, cpu);
  const double round_s = duration_s / rounds;
  const auto round_ticks = static_cast<std::uint64_t>(round_s * 1e6 / period_us);
  Merged loop_lat;
  Merged ct_lat;
  LoopTotals tot;
  std::uint64_t ct_overflows = 0;
  bool ct_ok = run_cyclictest;
  for (int r = 0; r < rounds; ++r) {
    const int dma_fd = dma_request();
    run_loop_round(cfg, round_ticks, cpu == 0 ? 1 : 0, loop_lat, tot);
    release_cpu_dma_latency(dma_fd);
    if (ct_ok)
      ct_ok = run_cyclictest_round(priority, period_us, cpu, std::max(1L, std::lround(round_s)),
                                   ct_lat, ct_overflows);
    std::fprintf(stderr, "round %d/%d done\n", r + 1, rounds);
  }
  if (run_cyclictest && !ct_ok)
    std::printf("cyclictest: failed: install rt-tests (scripts/deps/runtime.txt)\n");
  std::printf("realtime: mlockall %s, SCHED_FIFO %s, pinned %s%s%s\n",
              proc.locked ? "ok" : "FAILED", tot.report.fifo ? "ok" : "FAILED",
              tot.report.pinned ? "ok" : "FAILED", tot.report.ok && proc.ok ? "" : "\n  ",
              tot.report.ok ? proc.text : tot.report.text);
  std::printf("loop: %llu cycles, %llu overruns (missed periods skipped), cycle max %.1f us\n",
              static_cast<unsigned long long>(tot.cycles),
              static_cast<unsigned long long>(tot.overruns), tot.cycle_max_us);
  std::printf(
      "worker: %llu batches, %llu publishes of %zu KB snapshots, %llu superseded, "
      "%llu acquired by the RT loop, %llu training failures, max train+export %.1f us\n",
      static_cast<unsigned long long>(tot.batches), static_cast<unsigned long long>(tot.published),
      sizeof(BenchSnapshot) / 1024, static_cast<unsigned long long>(tot.superseded),
      static_cast<unsigned long long>(tot.acquired),
      static_cast<unsigned long long>(tot.train_failures), tot.train_max_us);
  std::printf("missed publishes: %llu (every trained batch was published: %s)\n",
              static_cast<unsigned long long>(tot.batches - tot.published),
              tot.batches == tot.published ? "yes" : "NO");
  if (ct_overflows > 0)
    std::printf("cyclictest: %llu samples above 20 ms\n",
                static_cast<unsigned long long>(ct_overflows));
  const Stats loop = loop_lat.stats();
  const Stats ct = ct_ok ? ct_lat.stats() : Stats{};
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
      std::fprintf(f, "latency_us,ogpoe_count,cyclictest_count\n");
      for (std::size_t us = 0; us < loop_lat.at_us.size(); ++us)
        if (loop_lat.at_us[us] != 0 || ct_lat.at_us[us] != 0)
          std::fprintf(f, "%zu,%llu,%llu\n", us,
                       static_cast<unsigned long long>(loop_lat.at_us[us]),
                       static_cast<unsigned long long>(ct_lat.at_us[us]));
      std::fclose(f);
    }
  }
  return 0;
}
