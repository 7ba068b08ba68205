// ogpoe-ctr-experiments: both CTR experiments of the OGPoE paper (Section V) on the simulated
// robot, printing the results table (docs/results/ctr.md).
//   ogpoe-ctr-experiments [--realtime | --direct] [--quick] [--config paper|default]
//       [--csv-dir DIR] [--learned-mean constant|linear] [--signal-variance-upper MM2] [--lambda L]
//       [--alpha-scale RAD] [--beta-scale M] [--no-tick-predictions]
// Default: through the runtime (RT loop, worker, triple buffer, HAL over the simulated drives and
// tracker) in lock-step simulated time. --realtime: the same at 1 kHz wall clock (SCHED_FIFO when
// permitted). --direct: the models called directly (cross-check, no runtime).
// --csv-dir writes free_space.csv and dynamic_load.csv for sim/experiments/plot_ctr.py.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

#include "ctr_experiments.hpp"
#include "ctr_runtime.hpp"
#include "ogpoe/runtime/realtime.hpp"

using namespace ogpoe::ctr::experiments;

namespace {

// --learned / --hybrid / --gp KEY=VALUE: one model's fit settings (ModelFitOverrides). Every KEY
// is listed once, here: the parser, the printout and the usage text iterate over it. f gets the
// key, the field and whether it is set (unset: NaN / negative, ModelFitOverrides).
template <class V, class F>
void for_each_setting(V& v, F&& f) {
  f("lambda", v.lambda, v.lambda > 0);
  f("sf2-upper", v.signal_variance_upper_mm2, v.signal_variance_upper_mm2 > 0);
  f("sn2-lower", v.noise_variance_lower_mm2, v.noise_variance_lower_mm2 > 0);
  f("sn2-upper", v.noise_variance_upper_mm2, v.noise_variance_upper_mm2 > 0);
  f("ell-lower", v.lengthscale_lower, v.lengthscale_lower > 0);
  f("ell-upper", v.lengthscale_upper, v.lengthscale_upper > 0);
  f("prior-std", v.log_prior_std, v.log_prior_std >= 0);
  f("iterations", v.max_iterations, v.max_iterations >= 0);
  f("shared-after", v.shared_hyper_after_samples, v.shared_hyper_after_samples >= 0);
  f("frozen-iterations", v.frozen_max_iterations, v.frozen_max_iterations >= 0);
  f("nearest", v.fusion_nearest, v.fusion_nearest >= 0);
  f("forgetting", v.forgetting, v.forgetting > 0);
  f("global", v.global_expert, v.global_expert >= 0);
}

bool parse_override(const char* kv, ModelFitOverrides& v) {
  const char* eq = std::strchr(kv, '=');
  if (eq == nullptr) return false;
  const std::string key(kv, static_cast<std::size_t>(eq - kv));
  char* end = nullptr;
  const double x = std::strtod(eq + 1, &end);
  if (end == eq + 1 || *end != '\0') return false;
  bool found = false;
  for_each_setting(v, [&](const char* k, auto& field, bool) {
    if (key != k) return;
    field = static_cast<std::decay_t<decltype(field)>>(x);
    found = true;
  });
  return found;
}

std::string setting_keys() {
  std::string keys;
  ModelFitOverrides none;
  for_each_setting(none, [&](const char* k, auto&, bool) {
    if (!keys.empty()) keys += ' ';
    keys += k;
  });
  return keys;
}

void print_overrides(const char* name, const ModelFitOverrides& v) {
  std::string s;
  char buf[64];
  for_each_setting(v, [&](const char* key, const auto& x, bool set) {
    if (!set) return;
    std::snprintf(buf, sizeof buf, " %s=%g", key, static_cast<double>(x));
    s += buf;
  });
  std::printf("%s model settings:%s\n", name, s.empty() ? " shared" : s.c_str());
}

void print_row(const char* label, const ErrorStats& s) {
  std::printf("  %-34s %6.2f +- %5.2f mm   max %6.2f mm\n", label, s.mean, s.std, s.max);
}

void print_q(const char* label, const Quantiles& q, const char* unit) {
  std::printf("  %-40s median %8.3f  p99 %8.3f  max %8.3f  mean %8.3f %s (n %ld)\n", label,
              q.median, q.p99, q.max, q.mean, unit, q.count);
}

void print_runtime(const RuntimeMetrics& m) {
  std::printf("  runtime: %s, %.1f s %s (%.1f s wall), %llu ticks, stop: %s\n",
              m.realtime ? "real time" : "lock-step", m.duration_s,
              m.realtime ? "wall clock" : "simulated", m.wall_s,
              static_cast<unsigned long long>(m.ticks), m.stop_reason.c_str());
  if (m.realtime)
    std::printf("  RT thread: %s; memory %s\n",
                m.fifo ? "SCHED_FIFO"
                       : "SCHED_OTHER (SCHED_FIFO not permitted: no CAP_SYS_NICE / "
                         "RLIMIT_RTPRIO), periodic via clock_nanosleep(TIMER_ABSTIME)",
                m.memory_locked ? "locked" : "not locked");
  std::printf(
      "  deadline misses of the 1 kHz loop: %llu missed periods (runtime counter%s); cycles with "
      "RT work > 1 ms: %llu of %ld in thread CPU time, %llu in wall time (incl. preemption)\n",
      static_cast<unsigned long long>(m.overruns), m.realtime ? "" : ", simulated clock",
      static_cast<unsigned long long>(m.cycles_over_budget_cpu), m.cycle_us.count,
      static_cast<unsigned long long>(m.cycles_over_budget));
  print_q("RT work per cycle, thread CPU [us]", m.cycle_cpu_us, "us");
  print_q("RT work per cycle, wall [us]", m.cycle_us, "us");
  if (m.realtime) {
    std::printf("  loop rate achieved: %.1f cycles per wall-clock second\n",
                m.duration_s > 0 ? static_cast<double>(m.ticks) / m.duration_s : 0.0);
    print_q("wake-up latency [us]", m.wake_latency_us, "us");
    std::printf("  wake-ups >= 1 ms late (thread stalls): %llu\n",
                static_cast<unsigned long long>(m.late_wakeups));
  }
  print_q("update learned (1 sample) wall [ms]", m.learned_update_ms, "ms");
  print_q("update learned (1 sample) thread CPU [ms]", m.learned_update_cpu_ms, "ms");
  print_q("update hybrid (1 sample) wall [ms]", m.hybrid_update_ms, "ms");
  print_q("update hybrid (1 sample) thread CPU [ms]", m.hybrid_update_cpu_ms, "ms");
  std::printf("  updates: %.1f per s achieved (learned), capacity 1/median = %.0f per s\n",
              m.updates_per_s,
              m.learned_update_ms.median > 0 ? 1e3 / m.learned_update_ms.median : 0);
  print_q("predict learned (RT loop) [us]", m.predict_learned_us, "us");
  print_q("predict hybrid (RT loop, +Cosserat) [us]", m.predict_hybrid_us, "us");
  print_q("predict analytical (RT loop) [us]", m.predict_analytical_us, "us");
  std::printf(
      "  predictions in the RT loop: %llu (learned + hybrid) in %llu learning-state cycles: %.0f "
      "Hz\n",
      static_cast<unsigned long long>(m.predictions),
      static_cast<unsigned long long>(m.learning_ticks), m.prediction_rate_hz);
  print_q("sample -> snapshot with it in the RT loop", m.model_wait_ms, "ms");
  std::printf(
      "  init samples %llu, batches %llu, train failures %llu, samples dropped %llu, I/O errors "
      "%llu, rejected targets %llu, points predicted on a stale model %llu\n",
      static_cast<unsigned long long>(m.init_samples), static_cast<unsigned long long>(m.batches),
      static_cast<unsigned long long>(m.train_failures),
      static_cast<unsigned long long>(m.samples_dropped),
      static_cast<unsigned long long>(m.io_errors),
      static_cast<unsigned long long>(m.rejected_targets),
      static_cast<unsigned long long>(m.stale_points));
  if (!m.rt_setup.empty()) std::printf("  runtime log:\n%s", m.rt_setup.c_str());
}

void print_timing(const Result& r) {
  if (r.runtime.used) {
    print_runtime(r.runtime);
    std::printf("  failed solves %d, failed updates %d\n", r.failed_solves, r.failed_updates);
    return;
  }
  const Timing& t = r.timing;
  std::printf("  update (1 sample): learned %.3f ms mean, %.3f ms max; hybrid %.3f ms mean\n",
              t.update_mean_ms, t.update_max_ms, t.hybrid_update_mean_ms);
  std::printf(
      "  prediction: learned %.1f us mean (%.0f Hz), %.1f us max; hybrid %.1f us; analytical "
      "%.1f us\n",
      t.predict_mean_us, 1e6 / t.predict_mean_us, t.predict_max_us, t.hybrid_predict_mean_us,
      t.analytical_predict_mean_us);
  std::printf("  update (1 sample), thread CPU time: learned %.3f ms mean, %.3f ms max\n",
              t.update_cpu_mean_ms, t.update_cpu_max_ms);
  std::printf("  failed solves %d, failed updates %d\n", r.failed_solves, r.failed_updates);
}

}  // namespace

int main(int argc, char** argv) {
  ExperimentOptions o;
  std::string csv_dir;
  bool direct = false;
  bool run_free = true, run_load = true;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--csv-dir") == 0 && has_value) {
      csv_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      // The CI version (tests/experiments): shorter paths, same models.
      o.workspace_points = kQuickWorkspacePoints;
      o.triangle_points_per_edge = kQuickTrianglePointsPerEdge;
    } else if (std::strcmp(argv[i], "--only") == 0 && has_value) {
      // One experiment only (sweeps); the CSV of the other is not written.
      const char* v = argv[++i];
      run_free = std::strcmp(v, "free") == 0;
      run_load = std::strcmp(v, "load") == 0;
      if (!run_free && !run_load) {
        std::fprintf(stderr, "--only: free or load\n");
        return 2;
      }
    } else if (std::strcmp(argv[i], "--points") == 0 && has_value) {
      // The first N points of the workspace trajectory (the HIL comparison with ogpoe-robot).
      o.points_limit = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--passes") == 0 && has_value) {
      o.passes = std::atoi(argv[++i]);
      if (o.passes < 1 || o.passes > 2) {
        std::fprintf(stderr, "--passes: 1 or 2\n");
        return 2;
      }
    } else if (std::strcmp(argv[i], "--tracker-latency-ms") == 0 && has_value) {
      o.tracker_latency_ms = std::atof(argv[++i]);
      if (!(o.tracker_latency_ms >= 0 && o.tracker_latency_ms <= 100)) {
        std::fprintf(stderr, "--tracker-latency-ms: 0 .. 100\n");
        return 2;
      }
    } else if (std::strcmp(argv[i], "--align-latency") == 0) {
      o.align_tracker_latency = true;
    } else if (std::strcmp(argv[i], "--tracker-seed") == 0 && has_value) {
      o.tracker_seed = std::strtoull(argv[++i], nullptr, 0);
    } else if (std::strcmp(argv[i], "--realtime") == 0) {
      o.realtime = true;
    } else if (std::strcmp(argv[i], "--direct") == 0) {
      direct = true;
    } else if (std::strcmp(argv[i], "--no-tick-predictions") == 0) {
      o.predict_every_tick = false;
    } else if (std::strcmp(argv[i], "--learned-mean") == 0 && has_value) {
      const char* v = argv[++i];
      if (std::strcmp(v, "constant") == 0) {
        o.learned_mean = LearnedMean::Constant;
      } else if (std::strcmp(v, "linear") == 0) {
        o.learned_mean = LearnedMean::Linear;
      } else {
        std::fprintf(stderr, "--learned-mean: constant or linear\n");
        return 2;
      }
    } else if (std::strcmp(argv[i], "--max-iterations") == 0 && has_value) {
      o.max_iterations = std::atoi(argv[++i]);
      o.max_iterations_given = true;
    } else if (std::strcmp(argv[i], "--config") == 0 && has_value) {
      const char* v = argv[++i];
      if (std::strcmp(v, "default") != 0 && std::strcmp(v, "paper") != 0) {
        std::fprintf(stderr, "--config: default or paper\n");
        return 2;
      }
      o.library_default = std::strcmp(v, "default") == 0;
    } else if (std::strcmp(argv[i], "--signal-variance-upper") == 0 && has_value) {
      o.signal_variance_upper_mm2 = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--lambda") == 0 && has_value) {
      o.lambda = std::atof(argv[++i]);
      o.lambda_given = true;
    } else if (std::strcmp(argv[i], "--alpha-scale") == 0 && has_value) {
      o.alpha_scale_rad = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--beta-scale") == 0 && has_value) {
      o.beta_scale_m = std::atof(argv[++i]);
    } else if ((std::strcmp(argv[i], "--learned") == 0 || std::strcmp(argv[i], "--hybrid") == 0 ||
                std::strcmp(argv[i], "--gp") == 0) &&
               has_value) {
      const bool learned = argv[i][2] != 'h', hybrid = argv[i][2] != 'l';
      const char* kv = argv[++i];
      if ((learned && !parse_override(kv, o.learned_fit)) ||
          (hybrid && !parse_override(kv, o.hybrid_fit))) {
        std::fprintf(stderr, "bad model setting %s (KEY=VALUE, KEY one of %s)\n", kv,
                     setting_keys().c_str());
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--realtime | --direct] [--quick] [--config paper|default] [--points N] "
          "[--passes 1|2] "
          "[--tracker-latency-ms L [--align-latency]] "
          "[--csv-dir DIR] "
          "[--learned-mean "
          "constant|linear] [--signal-variance-upper MM2] [--lambda L] [--alpha-scale RAD] "
          "[--beta-scale M] [--max-iterations N] [--no-tick-predictions] [--learned|--hybrid|--gp "
          "KEY=VALUE]...\n",
          argv[0]);
      return 2;
    }
  }
  if (direct && o.realtime) {
    std::fprintf(stderr, "--direct and --realtime exclude each other\n");
    return 2;
  }
  std::printf(
      "OGPoE<D=6, M=25, R=3, K=64>, lambda %.2f, inputs (q - q0) / [%.4g m x3, %.4g rad x3], "
      "learned prior mean %s, signal variance <= %.3g mm^2, noise variance in [%.4g, %.4g] "
      "mm^2, forgetting %.3g per sample\n",
      o.lambda, o.beta_scale_m, o.alpha_scale_rad,
      o.learned_mean == LearnedMean::Constant ? "constant (paper)" : "linear least squares",
      o.signal_variance_upper_mm2, o.noise_variance_lower_mm2, o.noise_variance_upper_mm2,
      o.forgetting);
  print_overrides("learned", o.learned_fit);
  print_overrides("hybrid", o.hybrid_fit);
  if (direct) {
    std::printf("driver: models called directly (no runtime), one sample per update\n");
  } else if (o.realtime) {
    std::printf("driver: runtime, real time at 1 kHz; SCHED_FIFO %s\n",
                ogpoe::runtime::have_rt_privileges()
                    ? "permitted"
                    : "NOT permitted (no CAP_SYS_NICE / RLIMIT_RTPRIO): the RT thread runs "
                      "SCHED_OTHER, periodic via clock_nanosleep(TIMER_ABSTIME)");
  } else {
    std::printf(
        "driver: runtime (RT loop, worker, triple buffer, HAL over simulated CiA 402 "
        "drives and NDI tracker), lock-step simulated time\n");
  }

  const auto t0 = std::chrono::steady_clock::now();
  Result fs;
  if (run_free) {
    fs = direct ? run_free_space(o) : run_free_space_runtime(o);
    if (fs.steps.empty()) {
      std::printf("free-space run failed: %s\n", fs.runtime.stop_reason.c_str());
      return 1;
    }
    std::printf("\nFree space: 50 near-home samples, %d-point trajectory x %d\n",
                o.workspace_points, o.passes);
    for (int pass = -1; pass < o.passes; ++pass) {
      for (int m = 0; m < kModels; ++m) {
        for (int t = 0; t < 2; ++t) {
          char label[64];
          std::snprintf(label, sizeof label, "%s %s vs %s",
                        pass < 0 ? "all " : (pass == 0 ? "pass1" : "pass2"), kModelNames[m],
                        t ? "true" : "measured");
          print_row(label, pass_stats(fs, m, pass, t != 0));
        }
      }
    }
    std::printf("  experts K at end: learned %d, hybrid %d\n", fs.steps.back().experts_learned,
                fs.steps.back().experts_hybrid);
    print_timing(fs);
  }

  Result dl;
  if (run_load) {
    dl = direct ? run_dynamic_load(o) : run_dynamic_load_runtime(o);
    std::printf("\nDynamic load: triangle %d points x %d, obstacle on pass 1 only\n",
                3 * o.triangle_points_per_edge, o.passes);
    if (dl.steps.empty()) {
      std::printf("  dynamic-load run failed: %s\n",
                  dl.runtime.used ? dl.runtime.stop_reason.c_str() : "triangle trajectory");
      return 1;
    }
    for (int pass = -1; pass < o.passes; ++pass)
      for (int m = 0; m < kModels; ++m) {
        char label[64];
        std::snprintf(label, sizeof label, "%s %s vs measured",
                      pass < 0 ? "all " : (pass == 0 ? "pass1" : "pass2"), kModelNames[m]);
        print_row(label, pass_stats(dl, m, pass, false));
      }
    // Contact events: first contact, first step after leaving the obstacle, and (pass 2) the first
    // step of the former contact region, i.e. after the removal.
    int contact_on = -1, contact_off = -1, removed = -1;
    for (std::size_t i = 0; i < dl.steps.size(); ++i) {
      const StepRecord& s = dl.steps[i];
      if (s.pass != 0) break;
      if (s.in_contact && contact_on < 0) contact_on = static_cast<int>(i);
      if (!s.in_contact && contact_on >= 0 && contact_off < 0) contact_off = static_cast<int>(i);
    }
    int contacts = 0;
    for (const StepRecord& s : dl.steps) contacts += s.in_contact ? 1 : 0;
    if (contact_on >= 0) removed = contact_on + 3 * o.triangle_points_per_edge;
    std::printf("  contact at %d steps (pass-1 steps %d..%d)\n", contacts, contact_on,
                contact_off - 1);
    constexpr double kThreshold = 1.5;
    // Each event's disturbance must start before the next event (contact -> leaving -> end of
    // pass 1; removal -> end of the former contact region).
    const int pass_len = 3 * o.triangle_points_per_edge;
    for (int m = 1; m < kModels; ++m) {
      std::printf(
          "  %-8s recovery to < %.1f mm (5 steps): after contact %d, after leaving %d, after "
          "removal %d steps\n",
          kModelNames[m], kThreshold, recovery_steps(dl, m, contact_on, kThreshold, 5, contact_off),
          recovery_steps(dl, m, contact_off, kThreshold, 5, pass_len),
          recovery_steps(dl, m, removed, kThreshold, 5, contact_off + pass_len));
    }
    // Where the error comes from: mean error vs measured over the segments of each pass (pass 2's
    // "former contact" steps are the un-learning after the removal).
    if (contact_on >= 0 && contact_off > contact_on) {
      const int seg[6][2] = {{0, contact_on},
                             {contact_on, contact_off},
                             {contact_off, pass_len},
                             {pass_len, pass_len + contact_on},
                             {pass_len + contact_on, pass_len + contact_off},
                             {pass_len + contact_off, 2 * pass_len}};
      std::printf(
          "  segments, mean error vs measured [mm]: pass 1 before contact / contact / after; "
          "pass 2 before / former contact region / after\n");
      for (int m = 0; m < kModels; ++m) {
        std::printf("    %-10s", kModelNames[m]);
        for (const auto& g : seg) {
          double sum = 0;
          int n = 0;
          for (int i = g[0]; i < g[1] && i < static_cast<int>(dl.steps.size()); ++i, ++n)
            sum += dl.steps[static_cast<std::size_t>(i)].error_measured_mm[m];
          std::printf(" %6.2f", n > 0 ? sum / n : 0.0);
        }
        std::printf("\n");
      }
    }
    print_timing(dl);
  }
  std::printf("\ntotal %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!csv_dir.empty()) {
    if ((run_free && !write_csv(fs, csv_dir + "/free_space.csv")) ||
        (run_load && !write_csv(dl, csv_dir + "/dynamic_load.csv"))) {
      std::fprintf(stderr, "cannot write CSV to %s\n", csv_dir.c_str());
      return 1;
    }
  }
  return 0;
}
