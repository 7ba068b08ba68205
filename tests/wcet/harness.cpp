// WCET harness (issue 10, docs/wcet.md). Measures, pinned to one CPU:
//   predict() of the fused model at both paper shapes with K = kMaxExperts experts, in three
//   conditions: warm caches, caches flushed before each call (a walk over a buffer larger than the
//   last-level cache), and with a noisy neighbour process streaming through memory;
//   one bound + gradient evaluation (online branch), the L-BFGS-B optimiser's own work between
//   evaluations (one iteration minus its objective calls), one full expert update
//   (D=21, M=50, N=100, default caps: 30 iterations, 60 evaluations); and a control: a pure
//   register-only spin of the predict's duration, timed the same way (the platform's own tail).
// Every buffer is allocated during initialisation; the whole measurement phase runs inside one
// AllocationScope and the harness fails if it saw a heap call. The figures are observed maxima on
// this machine, not guarantees. Modes: (default) the long run, --quick (CI-sized), --smoke
// (functional only, registered in ctest; under qemu no timing is meaningful).
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "wcet_shapes.hpp"

namespace {

using namespace ogpoe::wcet;
using Clock = std::chrono::steady_clock;

struct Options {
  long calls = 1000000;       // predict calls per shape and condition
  long flushed_calls = -1;    // flushed condition (each call walks the buffer); -1: calls
  long bound_calls = 20000;   // bound + gradient evaluations
  long optimiser_runs = 200;  // L-BFGS-B runs (each up to 30 iterations)
  long updates = 1000;        // full expert updates
  int fixture_iterations = 20;
  std::size_t flush_bytes = std::size_t{64} << 20;  // > the LLC of the machines we target
  int cpu = -1;
  int neighbour_cpu = -1;
  std::string out = "wcet-out";
  bool smoke = false;
};

// Static storage: the models are megabytes.
SarcosModel g_sarcos;
CtrModel g_ctr;
SarcosModel::Snapshot g_sarcos_snap;
CtrModel::Snapshot g_ctr_snap;
SarcosBound g_bound;
SarcosBound::Gradient g_grad;
SarcosLbfgsb g_optimizer;
SarcosVec g_x0, g_x, g_lower, g_upper;
SarcosExpert g_saved_expert, g_work_expert;
constexpr int kQueries = 4096;
double g_sarcos_q[kSarcosD * kQueries];
double g_ctr_q[kCtrD * kQueries];
double g_batch_x[kSarcosD * kBatch], g_batch_y[kSarcosR * kBatch];

std::int64_t now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// Progress without the heap: snprintf into a stack buffer, write(2).
void progress(const char* what, long done, long total) noexcept {
  char line[160];
  const int n = std::snprintf(line, sizeof line, "  %-28s %ld/%ld\n", what, done, total);
  if (n > 0) (void)!write(2, line, static_cast<std::size_t>(n));
}

struct Series {
  std::string name;
  std::string unit = "ns";
  std::vector<float> v;  // reserved at initialisation
  long n = 0;
  void push(double x) noexcept {
    if (n < static_cast<long>(v.size())) v[static_cast<std::size_t>(n++)] = static_cast<float>(x);
  }
};

struct Stats {
  double min, median, p99, p999, max, mean;
};

Stats stats_of(const Series& s, std::vector<float>& scratch) {
  const auto n = static_cast<std::size_t>(s.n);
  scratch.assign(s.v.begin(), s.v.begin() + static_cast<long>(n));
  std::sort(scratch.begin(), scratch.end());
  auto q = [&](double p) {
    std::size_t i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(n)));
    i = i == 0 ? 0 : i - 1;
    return static_cast<double>(scratch[std::min(i, n - 1)]);
  };
  double sum = 0.0;
  for (float x : scratch) sum += x;
  return {scratch.front(), q(0.5), q(0.99), q(0.999), scratch.back(), sum / static_cast<double>(n)};
}

// Reads every cache line of a buffer larger than the LLC: evicts the model's data and code-side
// data structures (docs/wcet.md, "flushed").
volatile unsigned g_flush_sink = 0;
volatile std::uint64_t sink_spin = 0;
void flush_caches(const unsigned char* buf, std::size_t bytes) noexcept {
  unsigned acc = 0;
  for (std::size_t i = 0; i < bytes; i += 64) acc += buf[i];
  g_flush_sink = g_flush_sink + acc;
}

// The control: a dependent chain of integer multiply-adds, no memory access. Its duration does not
// depend on caches or data, so whatever tail it shows (interrupts, the hypervisor taking the vCPU,
// SMIs) is the platform's, not the code's.
__attribute__((noinline)) std::uint64_t spin(long iterations) noexcept {
  std::uint64_t x = 0x9e3779b97f4a7c15ull;
  for (long i = 0; i < iterations; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    __asm__ volatile("" : "+r"(x));
  }
  return x;
}

// The kernel stops SCHED_FIFO tasks that ran sched_rt_runtime_us (950 ms) of a 1 s period for
// the rest of it (docs/wcet.md): a measurement loop that never sleeps would time those 50 ms
// pauses. Resting 100 ms (untimed) after every 400 ms of measuring keeps every 1 s window under
// 900 ms of run time, so no sample contains a throttle.
struct ThrottleGuard {
  bool active = false;
  std::int64_t since = 0;
  void rest_if_due() noexcept;
};

int pick_cpu(int requested) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  if (requested >= 0) return CPU_ISSET(requested, &set) ? requested : -1;
  int last = -1;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) last = c;
  return last;
}

bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
}

// The noisy neighbour: a child process pinned to `cpu` that, once released through the pipe,
// streams reads and writes through its own 2x-LLC buffer until killed.
pid_t start_neighbour(int cpu, std::size_t bytes, int& release_fd) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[1]);
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the harness, even if it crashes
    if (getppid() == 1) _exit(0);
    if (cpu >= 0) pin_to(cpu);
    std::vector<unsigned char> buf(2 * bytes, 1);
    char go = 0;
    if (read(fds[0], &go, 1) != 1) _exit(0);
    for (unsigned round = 0;; ++round)
      for (std::size_t i = 0; i < buf.size(); i += 64)
        buf[i] = static_cast<unsigned char>(buf[i] + round);
  }
  close(fds[0]);
  release_fd = fds[1];
  return pid;
}

struct ObjectiveTimer {
  std::int64_t last_exit = 0;
  std::int64_t entry = 0;
  Series* gaps = nullptr;
  Series* evals = nullptr;
};
void objective_hook(void* context, int phase) noexcept {
  auto* t = static_cast<ObjectiveTimer*>(context);
  const std::int64_t now = now_ns();
  if (phase == 0) {
    if (t->last_exit != 0) t->gaps->push(static_cast<double>(now - t->last_exit));
    t->entry = now;
  } else {
    t->evals->push(static_cast<double>(now - t->entry));
    t->last_exit = now;
  }
}

void set_optimiser_problem(const SarcosExpert& e) {
  constexpr int D = kSarcosD, M = kSarcosM;
  g_x0(0) = e.hyper.kernel.log_sf2;
  g_x0.segment<D>(1) = e.hyper.kernel.log_ell;
  g_x0(D + 1) = e.hyper.log_sn2;
  g_x0.tail<D * M>() = Eigen::Map<const Eigen::Matrix<double, D * M, 1>>(e.Z.data());
  // The trainer's default box (types.hpp ExpertFitOptions, lengthscale <= 2 lambda = 2).
  const double inf = std::numeric_limits<double>::infinity();
  g_lower.setConstant(-inf);
  g_upper.setConstant(inf);
  g_lower(0) = std::log(1e-2);
  g_upper(0) = std::log(1e2);
  g_lower.segment<D>(1).setConstant(std::log(1e-3));
  g_upper.segment<D>(1).setConstant(std::log(2.0));
  g_lower(D + 1) = std::log(1e-6);
  g_upper(D + 1) = std::log(1e1);
}

void ThrottleGuard::rest_if_due() noexcept {
  if (!active) return;
  const std::int64_t t = now_ns();
  if (t - since < 400000000) return;
  timespec rest{0, 100000000};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &rest, &rest) == EINTR) {
  }
  since = now_ns();
}

std::string machine_label() {
  utsname u{};
  uname(&u);
  std::string cpu = "unknown CPU";
  if (FILE* f = std::fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      if (std::strncmp(line, "model name", 10) == 0) {
        const char* c = std::strchr(line, ':');
        if (c != nullptr) cpu = c + 2;
        cpu.erase(cpu.find_last_not_of("\n ") + 1);
        break;
      }
    }
    std::fclose(f);
  }
  char date[64];
  const std::time_t t = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return cpu + ", " + u.machine + ", Linux " + u.release + ", " + date + ", " + __VERSION__;
}

void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--quick | --smoke] [--calls N] [--flushed-calls N] [--bound-calls N]\n"
               "          [--updates N]\n"
               "          [--optimiser-runs N] [--cpu C] [--neighbour-cpu C] [--flush-mib N]\n"
               "          [--out DIR]\n",
               argv0);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        usage(argv[0]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") {
      o.calls = 10000;
      o.bound_calls = 1000;
      o.optimiser_runs = 10;
      o.updates = 50;
    } else if (a == "--smoke") {
      o.smoke = true;
      o.calls = 200;
      o.bound_calls = 5;
      o.optimiser_runs = 1;
      o.updates = 2;
      o.fixture_iterations = 3;
      o.flush_bytes = std::size_t{4} << 20;
    } else if (a == "--calls") {
      o.calls = std::atol(next());
    } else if (a == "--flushed-calls") {
      o.flushed_calls = std::atol(next());
    } else if (a == "--bound-calls") {
      o.bound_calls = std::atol(next());
    } else if (a == "--updates") {
      o.updates = std::atol(next());
    } else if (a == "--optimiser-runs") {
      o.optimiser_runs = std::atol(next());
    } else if (a == "--cpu") {
      o.cpu = std::atoi(next());
    } else if (a == "--neighbour-cpu") {
      o.neighbour_cpu = std::atoi(next());
    } else if (a == "--flush-mib") {
      o.flush_bytes = static_cast<std::size_t>(std::atol(next())) << 20;
    } else if (a == "--out") {
      o.out = next();
    } else {
      usage(argv[0]);
      return 2;
    }
  }
  if (o.flushed_calls < 0) o.flushed_calls = o.calls;
  if (o.calls < 1 || o.flushed_calls < 1 || o.bound_calls < 1 || o.updates < 1 ||
      o.optimiser_runs < 1) {
    usage(argv[0]);
    return 2;
  }

  // --- Initialisation: CPU, memory, fixtures, every buffer.
  const std::string label = machine_label();
  const int cpu = pick_cpu(o.cpu);
  if (cpu < 0 || !pin_to(cpu)) {
    std::fprintf(stderr, "cannot pin to CPU %d\n", o.cpu);
    return 1;
  }
  int neighbour_cpu = o.neighbour_cpu;
  if (neighbour_cpu < 0) {
    // Default: another CPU of the process's original set (shares the LLC and the memory bus).
    neighbour_cpu = cpu;
    for (int c = 0; c < static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)); ++c)
      if (c != cpu) neighbour_cpu = c;
  }
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  sched_param sp{};
  sp.sched_priority = 80;
  // Not in --smoke (ctest): a functional run has no business taking a real-time priority.
  const bool fifo = !o.smoke && sched_setscheduler(0, SCHED_FIFO, &sp) == 0;

  std::printf(
      "WCET harness (%s)\n  machine: %s\n  pinned to CPU %d, noisy neighbour on CPU %d, "
      "mlockall %s, SCHED_FIFO %s\n",
      o.smoke ? "smoke: functional only, timings not meaningful" : "observed maxima", label.c_str(),
      cpu, neighbour_cpu, locked ? "yes" : "no (unprivileged)",
      fifo ? "yes" : (o.smoke ? "not tried (smoke)" : "no (unprivileged)"));
  std::fflush(stdout);
  if (build_sarcos_model(g_sarcos, o.fixture_iterations) != ogpoe::Status::Ok ||
      build_ctr_model(g_ctr, o.fixture_iterations) != ogpoe::Status::Ok ||
      prepare_online_bound(g_sarcos, g_bound) != ogpoe::Status::Ok) {
    std::fprintf(stderr, "fixture construction failed\n");
    return 1;
  }
  g_sarcos.export_snapshot(g_sarcos_snap);
  g_ctr.export_snapshot(g_ctr_snap);
  sarcos_queries(g_sarcos_q, kQueries);
  ctr_queries(g_ctr_q, kQueries);
  sarcos_batch(3, 7, g_batch_x, g_batch_y);
  g_saved_expert = g_sarcos.expert(3);
  set_optimiser_problem(g_sarcos.expert(0));

  std::vector<unsigned char> flush(o.flush_bytes, 1);
  const char* conditions[3] = {"warm", "flushed", "noisy"};
  std::vector<Series> series;
  series.reserve(24);  // add() hands out references: never reallocate
  auto add = [&](const std::string& name, long capacity, const char* unit = "ns") -> Series& {
    series.push_back(Series{name, unit, std::vector<float>(static_cast<std::size_t>(capacity)), 0});
    return series.back();
  };
  Series* pred[3][3] = {};
  for (int c = 0; c < 3; ++c) {
    pred[0][c] = &add(std::string("predict_sarcos_") + conditions[c], o.calls);
    pred[1][c] = &add(std::string("predict_ctr_") + conditions[c], o.calls);
    if (c < 2) pred[2][c] = &add(std::string("control_spin_") + conditions[c], o.calls);
  }
  Series& bound_s = add("bound_eval_sarcos_warm", o.bound_calls);
  Series& gaps_s = add("lbfgsb_work_between_evals", o.optimiser_runs * 130);
  Series& evals_s = add("lbfgsb_objective_eval", o.optimiser_runs * 130);
  Series& run_iter_s = add("lbfgsb_time_per_iteration", o.optimiser_runs);
  Series& update_s = add("full_update_sarcos_n100", o.updates);
  Series& update_iters = add("full_update_iterations", o.updates, "count");
  Series& update_evals = add("full_update_evaluations", o.updates, "count");
  std::vector<float> scratch(static_cast<std::size_t>(std::max(o.calls, o.optimiser_runs * 130)));
  scratch.clear();
  // Timer resolution/overhead, reported next to the figures.
  std::int64_t timer_min = 1 << 30;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t a = now_ns(), b = now_ns();
    timer_min = std::min(timer_min, b - a);
  }

  int release_fd = -1;
  const pid_t neighbour = start_neighbour(neighbour_cpu, o.flush_bytes, release_fd);
  if (neighbour < 0) {
    std::fprintf(stderr, "cannot start the noisy neighbour\n");
    return 1;
  }
  ObjectiveTimer timer;
  timer.gaps = &gaps_s;
  timer.evals = &evals_s;
  SarcosObjective objective;
  objective.bound = &g_bound;
  objective.scale = 1.0 / static_cast<double>(kBatch * kSarcosR);
  objective.hook = objective_hook;
  objective.context = &timer;
  ogpoe::ExpertFitOptions fit;  // the defaults: 30 iterations, 60 evaluations
  fit.lengthscale_upper = 2.0;  // 2 lambda, as the model sets it

  // The control spin lasts as long as the warm D = 21 predict (medians of short calibration runs).
  long spin_iterations = 1;
  {
    double mean[3], var[3];
    std::vector<double> t(501);
    for (double& ti : t) {
      const std::int64_t t0 = now_ns();
      predict_sarcos(g_sarcos_snap, g_sarcos_q, mean, var);
      ti = static_cast<double>(now_ns() - t0);
    }
    std::nth_element(t.begin(), t.begin() + 250, t.end());
    const double predict_ns = t[250];
    for (double& ti : t) {
      const std::int64_t t0 = now_ns();
      sink_spin = sink_spin + spin(100000);
      ti = static_cast<double>(now_ns() - t0);
    }
    std::nth_element(t.begin(), t.begin() + 250, t.end());
    spin_iterations = std::max(1L, static_cast<long>(100000.0 * predict_ns / t[250]));
  }
  ThrottleGuard guard;
  guard.active = fifo;
  guard.since = now_ns();

  // --- Measurement phase: no heap from here to the end of the scope.
  Eigen::internal::set_is_malloc_allowed(false);
  std::uint64_t heap_calls = 0;
  double sink = 0.0;
  bool ok = true;
  {
    ogpoe::test::AllocationScope scope;
    for (int c = 0; c < 3; ++c) {
      if (c == 2) {
        const char go = 1;
        ok = ok && write(release_fd, &go, 1) == 1;
        const std::int64_t until = now_ns() + 200000000;  // let it fill the LLC
        while (now_ns() < until) {
        }
      }
      for (int shape = 0; shape < 3; ++shape) {
        if (pred[shape][c] == nullptr) continue;
        Series& s = *pred[shape][c];
        const long calls = c == 1 ? std::min(o.flushed_calls, o.calls) : o.calls;
        progress(s.name.c_str(), 0, calls);
        double mean[3] = {}, var[3] = {};
        for (long i = 0; i < calls; ++i) {
          const int q = static_cast<int>(i % kQueries);
          if (c == 1) flush_caches(flush.data(), flush.size());
          const std::int64_t t0 = now_ns();
          bool r = true;
          if (shape == 0)
            r = predict_sarcos(g_sarcos_snap, g_sarcos_q + q * kSarcosD, mean, var);
          else if (shape == 1)
            r = predict_ctr(g_ctr_snap, g_ctr_q + q * kCtrD, mean, var);
          else
            sink_spin = sink_spin + spin(spin_iterations);
          const std::int64_t t1 = now_ns();
          s.push(static_cast<double>(t1 - t0));
          ok = ok && r;
          sink += mean[0] + var[0];
          guard.rest_if_due();
        }
      }
    }
    kill(neighbour, SIGKILL);

    progress(bound_s.name.c_str(), 0, o.bound_calls);
    const SarcosExpert& e0 = g_sarcos.expert(0);
    for (long i = 0; i < o.bound_calls; ++i) {
      double F = 0.0;
      const std::int64_t t0 = now_ns();
      const bool r = evaluate_bound_sarcos(g_bound, e0.hyper, e0.Z, 1e-6, F, &g_grad);
      const std::int64_t t1 = now_ns();
      bound_s.push(static_cast<double>(t1 - t0));
      ok = ok && r && std::isfinite(F);
      sink += F;
      guard.rest_if_due();
    }

    progress("lbfgsb runs", 0, o.optimiser_runs);
    ogpoe::LbfgsbOptions lo;
    lo.max_iterations = fit.max_iterations;
    lo.max_evaluations = fit.max_evaluations;
    for (long i = 0; i < o.optimiser_runs; ++i) {
      g_x = g_x0;
      timer.last_exit = 0;
      const std::int64_t t0 = now_ns();
      const ogpoe::LbfgsbResult res =
          minimize_sarcos(g_optimizer, objective, g_x, g_lower, g_upper, lo);
      const std::int64_t t1 = now_ns();
      if (res.iterations > 0) run_iter_s.push(static_cast<double>(t1 - t0) / res.iterations);
      ok = ok && std::isfinite(res.f);
      sink += res.f;
      guard.rest_if_due();
    }

    progress(update_s.name.c_str(), 0, o.updates);
    for (long i = 0; i < o.updates; ++i) {
      g_work_expert = g_saved_expert;
      ogpoe::ExpertUpdateReport rep;
      const std::int64_t t0 = now_ns();
      const ogpoe::Status st =
          update_sarcos(g_sarcos.trainer(), g_work_expert, g_batch_x, g_batch_y, kBatch, fit, &rep);
      const std::int64_t t1 = now_ns();
      update_s.push(static_cast<double>(t1 - t0));
      update_iters.push(rep.iterations);
      update_evals.push(rep.evaluations);
      ok = ok && st == ogpoe::Status::Ok;
      sink += rep.free_energy;
      guard.rest_if_due();
    }
    heap_calls = scope.count();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  waitpid(neighbour, nullptr, 0);
  close(release_fd);

  // --- Report.
  const std::string cmd = "mkdir -p '" + o.out + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "cannot create %s\n", o.out.c_str());
    return 1;
  }
  FILE* summary = std::fopen((o.out + "/summary.csv").c_str(), "w");
  if (summary == nullptr) return 1;
  std::fprintf(summary,
               "# machine: %s\n# cpu %d, neighbour cpu %d, flush buffer %zu MiB, "
               "K=%d, timer min delta %lld ns%s\n",
               label.c_str(), cpu, neighbour_cpu, o.flush_bytes >> 20, kMaxExperts,
               static_cast<long long>(timer_min), o.smoke ? ", SMOKE (not timing)" : "");
  std::fprintf(summary, "case,unit,n,min,median,p99,p99.9,max,mean\n");
  std::printf("\n  %-28s %8s %10s %10s %10s %10s %10s\n", "case (ns unless count)", "n", "min",
              "median", "p99", "p99.9", "max (obs.)");
  for (const Series& s : series) {
    if (s.n == 0) continue;
    const Stats st = stats_of(s, scratch);
    std::printf("  %-28s %8ld %10.0f %10.0f %10.0f %10.0f %10.0f\n", s.name.c_str(), s.n, st.min,
                st.median, st.p99, st.p999, st.max);
    std::fprintf(summary, "%s,%s,%ld,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f\n", s.name.c_str(),
                 s.unit.c_str(), s.n, st.min, st.median, st.p99, st.p999, st.max, st.mean);
    if (FILE* raw = std::fopen((o.out + "/" + s.name + ".f32").c_str(), "wb")) {
      std::fwrite(s.v.data(), sizeof(float), static_cast<std::size_t>(s.n), raw);
      std::fclose(raw);
    }
  }
  std::fclose(summary);
  const Stats warm = stats_of(*pred[0][0], scratch);
  std::printf("\n  predict D=21 M=50: %.1f ns per expert (warm median / K=%d); target 500 ns\n",
              warm.median / kMaxExperts, kMaxExperts);
  std::printf("  timer: min back-to-back delta %lld ns (included in every sample)\n",
              static_cast<long long>(timer_min));
  const Stats flushed = stats_of(*pred[0][1], scratch);
  std::printf("  flushed p99.9 / warm median (D=21): %.2f; target <= 5\n",
              flushed.p999 / warm.median);
  if (pred[2][0]->n > 0) {
    const Stats cw = stats_of(*pred[2][0], scratch);
    const Stats cf = stats_of(*pred[2][1], scratch);
    std::printf(
        "  platform control (register-only spin of %ld iterations): warm median %.0f p99 %.0f "
        "p99.9 %.0f ns; after a flush median %.0f p99 %.0f p99.9 %.0f ns\n",
        spin_iterations, cw.median, cw.p99, cw.p999, cf.median, cf.p99, cf.p999);
  }
  std::printf("  RT-throttle rests: %s\n", guard.active
                                               ? "100 ms after every 400 ms of measuring (untimed)"
                                               : "none (not SCHED_FIFO)");

  // Memory: sizeof and the stack frames of the RT-path TU.
  std::printf(
      "\n  sizeof: SarcosModel %zu, Snapshot %zu, Expert %zu, Predictor %zu, Trainer %zu,"
      " Bound %zu, Lbfgsb<1073> %zu\n          CtrModel %zu, Snapshot %zu\n",
      sizeof(SarcosModel), sizeof(SarcosModel::Snapshot), sizeof(SarcosExpert),
      sizeof(ogpoe::GpPredictor<kSarcosD, kSarcosM, kSarcosR>), sizeof(SarcosTrainer),
      sizeof(SarcosBound), sizeof(SarcosLbfgsb), sizeof(CtrModel), sizeof(CtrModel::Snapshot));
  // OGPOE_WCET_SU_FILE lists rt_path.cpp's frames first, then the library's ('|'-separated):
  // this report shows the first.
  const std::string su_files = OGPOE_WCET_SU_FILE;
  const std::string rt_su = su_files.substr(0, su_files.find('|'));
  if (FILE* su = std::fopen(rt_su.c_str(), "r")) {
    // The entry points and the predict chain; test_memory_bounds.cpp bounds them all.
    std::printf("  stack frames (-fstack-usage, rt_path.cpp; bytes, qualifier, function):\n");
    static char line[8192];
    long total = 0, frames = 0;
    while (std::fgets(line, sizeof line, su)) {
      char* t1 = std::strchr(line, '\t');
      if (t1 == nullptr) continue;
      *t1 = '\0';
      const long bytes = std::atol(t1 + 1);
      char* qual = std::strchr(t1 + 1, '\t');
      total += bytes;
      ++frames;
      const bool rt = std::strstr(line, "wcet::") || std::strstr(line, "fused_predict(") ||
                      std::strstr(line, "predict_from_cache(") || std::strstr(line, "ogpoe::fuse(");
      if (!rt) continue;
      char* name = std::strstr(line, "ogpoe::");
      char* bracket = name != nullptr ? std::strstr(name, " [with") : nullptr;
      if (bracket != nullptr) *bracket = '\0';
      if (qual != nullptr) qual[std::strcspn(qual, "\n")] = '\0';
      std::printf("    %7ld  %-16s %.110s\n", bytes, qual != nullptr ? qual + 1 : "",
                  name != nullptr ? name : line);
    }
    std::printf("    %ld frames in the TU, sum %ld bytes (the training-path bound)\n", frames,
                total);
    std::fclose(su);
  } else {
    std::printf("  stack frames: %s not found (built elsewhere?)\n", rt_su.c_str());
  }
  std::printf("\n  heap calls during measurement: %llu\n  results: %s/summary.csv\n",
              static_cast<unsigned long long>(heap_calls), o.out.c_str());
  if (!ok || !std::isfinite(sink)) {
    std::fprintf(stderr, "FAIL: a call failed or returned a non-finite value\n");
    return 1;
  }
  if (ogpoe::test::alloc_counting_available() && heap_calls != 0) {
    std::fprintf(stderr, "FAIL: %llu heap calls after initialisation\n",
                 static_cast<unsigned long long>(heap_calls));
    return 1;
  }
  return 0;
}
