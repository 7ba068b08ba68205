// ogpoe-ctr-experiments: both CTR experiments of the OGPoE paper (Section V) on the simulated
// robot, printing the results table (docs/results/ctr.md).
//   ogpoe-ctr-experiments [--quick] [--csv-dir DIR] [--lambda L] [--alpha-scale RAD] [--beta-scale
//   M]
// --csv-dir writes free_space.csv and dynamic_load.csv for sim/experiments/plot_ctr.py.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ctr_experiments.hpp"

using namespace ogpoe::ctr::experiments;

namespace {

void print_row(const char* label, const ErrorStats& s) {
  std::printf("  %-34s %6.2f +- %5.2f mm   max %6.2f mm\n", label, s.mean, s.std, s.max);
}

void print_timing(const Result& r) {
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
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--csv-dir") == 0 && has_value) {
      csv_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      // The CI version (tests/experiments): shorter paths, same models.
      o.workspace_points = kQuickWorkspacePoints;
      o.triangle_points_per_edge = kQuickTrianglePointsPerEdge;
    } else if (std::strcmp(argv[i], "--lambda") == 0 && has_value) {
      o.lambda = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--alpha-scale") == 0 && has_value) {
      o.alpha_scale_rad = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--beta-scale") == 0 && has_value) {
      o.beta_scale_m = std::atof(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--quick] [--csv-dir DIR] [--lambda L] [--alpha-scale RAD] [--beta-scale M]\n",
          argv[0]);
      return 2;
    }
  }
  std::printf(
      "OGPoE<D=6, M=25, R=3, K=64>, lambda %.2f, inputs (q - q0) / [%.4g m x3, %.4g rad x3]\n",
      o.lambda, o.beta_scale_m, o.alpha_scale_rad);

  const auto t0 = std::chrono::steady_clock::now();
  const Result fs = run_free_space(o);
  std::printf("\nFree space: 50 near-home samples, %d-point trajectory x %d\n", o.workspace_points,
              o.passes);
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

  const Result dl = run_dynamic_load(o);
  std::printf("\nDynamic load: triangle %d points x %d, obstacle on pass 1 only\n",
              3 * o.triangle_points_per_edge, o.passes);
  if (dl.steps.empty()) {
    std::printf("  triangle trajectory failed\n");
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
  print_timing(dl);
  std::printf("\ntotal %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!csv_dir.empty()) {
    if (!write_csv(fs, csv_dir + "/free_space.csv") ||
        !write_csv(dl, csv_dir + "/dynamic_load.csv")) {
      std::fprintf(stderr, "cannot write CSV to %s\n", csv_dir.c_str());
      return 1;
    }
  }
  return 0;
}
