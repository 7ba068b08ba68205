// Issue 14's robust configuration (ogpoe-sarcos --variants robust, ogpoe-stream --config robust;
// docs/results/robots.md) and the default configuration (OgpoeConfig's defaults) on two CI-sized
// streams: the first 3,000 real-SARCOS rows (skipped
// with a reason without the data) and a simulated Franka Panda stream generated here (sim/arm:
// 3,000 training rows, 1,000 test rows that vary the training motions). Bounds are measured
// values plus a margin (tests/sarcos/CMakeLists.txt). And the robustness claim itself: at the
// extreme radii the configuration is not worse than linear least squares on the same stream, with
// no capacity hit and only finite predictions: lambda 1 and 8 on SARCOS, lambda 1 on the arm.
// Not asserted, because it fails: lambda 8 on this short arm stream, 0.427 against linear 0.413
// (measured 2026-12-18; the warm-up's single expert learns theta under l <= 2 lambda = 16;
// docs/results/robots.md, open problems).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ogpoe/arm/arm_model.hpp"
#include "ogpoe/arm/data_set.hpp"
#include "shapes.hpp"

namespace {

std::string data_dir() {
  if (const char* e = std::getenv("OGPOE_DATA_DIR"); e != nullptr && *e != '\0') return e;
  if (std::string(OGPOE_SARCOS_DATA_DIR).size() > 0) return OGPOE_SARCOS_DATA_DIR;
  return "/work/shared/data";
}

// The default configuration (OgpoeConfig's defaults; ogpoe-sarcos --variants default), at a
// given lambda for the robustness checks.
sarcos::StreamOptions default_config(double lambda = 1.5) {
  sarcos::StreamOptions o = sarcos::default_options();
  o.lambda = lambda;
  o.prequential = true;
  o.all_fusions = false;
  return o;
}

sarcos::StreamOptions robust(double lambda) {
  sarcos::StreamOptions o = sarcos::robust_options(lambda);  // ogpoe-sarcos --variants robust
  o.prequential = true;
  o.all_fusions = false;
  return o;
}

// Held-out nMSE of linear least squares (inputs and intercept) for torque 1.
double linear_nmse(const sarcos::DataSet& ds) {
  Eigen::MatrixXd A(ds.train.n, sarcos::kInputs + 1);
  Eigen::VectorXd b(ds.train.n);
  for (int i = 0; i < ds.train.n; ++i) {
    for (int d = 0; d < sarcos::kInputs; ++d) A(i, d) = ds.train.row(i)[d];
    A(i, sarcos::kInputs) = 1.0;
    b(i) = ds.train.row(i)[sarcos::kInputs];
  }
  const Eigen::VectorXd w = A.colPivHouseholderQr().solve(b);
  std::vector<double> P(static_cast<std::size_t>(ds.test.n));
  for (int i = 0; i < ds.test.n; ++i) {
    double p = w(sarcos::kInputs);
    for (int d = 0; d < sarcos::kInputs; ++d) p += w(d) * ds.test.row(i)[d];
    P[static_cast<std::size_t>(i)] = p;
  }
  return sarcos::score(ds, {0}, P).nmse_held[0];
}

sarcos::DataSet panda_stream() {
  const ogpoe::arm::ArmModel arm = ogpoe::arm::panda();
  ogpoe::arm::DataSetOptions o;
  o.seed = 11;
  o.rows = o.train_rows = 3000;
  sarcos::DataSet ds;
  ds.name = "panda";
  ogpoe::arm::generate_rows(arm, o, ds.train.v);
  o.split = ogpoe::arm::Split::kTest;
  o.rows = 1000;
  ogpoe::arm::generate_rows(arm, o, ds.test.v);
  ds.train.n = 3000;
  ds.test.n = 1000;
  ds.held_out.assign(1000, 1);  // no test row is a training row
  ds.n_held_out = 1000;
  return ds;
}

// The first 3,000 real-SARCOS training rows and the first 1,200 test rows; false (with why) when
// the data is not there.
bool sarcos_first_3000(sarcos::DataSet& ds, std::string& err) {
  if (!sarcos::load_data_set(data_dir(), "real", ds, err)) return false;
  sarcos::truncate_train(ds, 3000);
  sarcos::truncate_test(ds, 1200);
  return true;
}

void check(const char* what, const sarcos::StreamResult& r, double ls) {
  const auto& s = r.fusion_scores[0].second;
  std::printf("%s lambda %g: K %d, hits %ld, held-out nMSE %.5f, prequential %.4f (linear %.4f)\n",
              what, r.opt.lambda, r.K, r.capacity_hits, s.nmse_held[0], r.preq_nmse[0], ls);
  EXPECT_TRUE(std::isfinite(s.nmse_held[0]) && std::isfinite(r.preq_nmse[0])) << what;
  EXPECT_EQ(r.capacity_hits, 0) << what;
  EXPECT_EQ(r.failed_updates, 0) << what;
  EXPECT_LT(s.nmse_held[0], ls) << what << ": worse than linear least squares";
}

TEST(RobustRegression, SarcosFirst3000RowsAndNeverWorseThanLinearAtLambda1And8) {
  sarcos::DataSet ds;
  std::string err;
  if (!sarcos_first_3000(ds, err)) GTEST_SKIP() << err;
  const double ls = linear_nmse(ds);
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, robust(1.5));
  check("sarcos robust", r, ls);
  EXPECT_LT(r.fusion_scores[0].second.nmse_held[0], OGPOE_ROBUST_SARCOS_NMSE_HELD_BOUND);
  EXPECT_LT(r.preq_nmse[0], OGPOE_ROBUST_SARCOS_PREQ_NMSE_BOUND);
  for (double lambda : {1.0, 8.0})
    check("sarcos robust", sarcos::run_m50_r1(ds, robust(lambda)), ls);
}

TEST(RobustRegression, SimulatedPandaAndNeverWorseThanLinearAtLambda1) {
  const sarcos::DataSet ds = panda_stream();
  const double ls = linear_nmse(ds);
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, robust(1.5));
  check("panda robust", r, ls);
  EXPECT_LT(r.fusion_scores[0].second.nmse_held[0], OGPOE_ROBUST_PANDA_NMSE_HELD_BOUND);
  check("panda robust", sarcos::run_m50_r1(ds, robust(1.0)), ls);
}

// The default configuration on the same streams: bounds from its measurements (CMakeLists.txt),
// and not worse than linear least squares at lambda 1 and 8 on both streams.
TEST(DefaultRegression, SarcosFirst3000RowsAndNeverWorseThanLinearAtLambda1And8) {
  sarcos::DataSet ds;
  std::string err;
  if (!sarcos_first_3000(ds, err)) GTEST_SKIP() << err;
  const double ls = linear_nmse(ds);
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, default_config());
  check("sarcos default", r, ls);
  EXPECT_LT(r.fusion_scores[0].second.nmse_held[0], OGPOE_DEFAULT_SARCOS_NMSE_HELD_BOUND);
  EXPECT_LT(r.preq_nmse[0], OGPOE_DEFAULT_SARCOS_PREQ_NMSE_BOUND);
  for (double lambda : {1.0, 8.0})
    check("sarcos default", sarcos::run_m50_r1(ds, default_config(lambda)), ls);
}

TEST(DefaultRegression, SimulatedPandaAndNeverWorseThanLinearAtLambda1And8) {
  const sarcos::DataSet ds = panda_stream();
  const double ls = linear_nmse(ds);
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, default_config());
  check("panda default", r, ls);
  EXPECT_LT(r.fusion_scores[0].second.nmse_held[0], OGPOE_DEFAULT_PANDA_NMSE_HELD_BOUND);
  for (double lambda : {1.0, 8.0})
    check("panda default", sarcos::run_m50_r1(ds, default_config(lambda)), ls);
}

}  // namespace
