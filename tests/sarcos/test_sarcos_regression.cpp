// CI-sized SARCOS regression (issue 6): the first 3,000 rows of the real SARCOS stream (30 batches
// of 100 after the first), scored on the first 1,200 test rows: the same stretch of trajectory
// (test row 2j is training row 5j), so the score measures learning, not extrapolation to parts
// of the trajectory the model has not reached. Two variants: the paper's protocol and the shared-
// hyperparameter variant (docs/results/sarcos.md). Bounds are the values measured on this
// machine plus a margin (tests/sarcos/CMakeLists.txt), so accuracy cannot regress silently.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "shapes.hpp"  // the runner at M = 50, compiled once in ogpoe_sarcos_core

namespace {

constexpr int kRows = 3000;
constexpr int kTestRows = 1200;

std::string data_dir() {
  if (const char* e = std::getenv("OGPOE_DATA_DIR"); e != nullptr && *e != '\0') return e;
  if (std::string(OGPOE_SARCOS_DATA_DIR).size() > 0) return OGPOE_SARCOS_DATA_DIR;
  return "/work/shared/data";
}

bool load(sarcos::DataSet& ds) {
  std::string err;
  if (!sarcos::load_data_set(data_dir(), "real", ds, err)) {
    std::printf("skipping: %s\n", err.c_str());
    return false;
  }
  sarcos::truncate_train(ds, kRows);
  sarcos::truncate_test(ds, kTestRows);
  return true;
}

void print(const char* what, const sarcos::StreamResult& r) {
  const auto& s = r.fusion_scores[0].second;
  std::printf("%s: K %d, %s nMSE %.5f (held-out %.5f), prequential nMSE %.5f, train %.1f s\n", what,
              r.K, r.fusion_scores[0].first.c_str(), s.nmse_all[0], s.nmse_held[0], r.preq_nmse[0],
              r.train_seconds);
}

TEST(SarcosRegression, DataSetIsTheRealSarcos) {
  sarcos::DataSet ds;
  std::string err;
  if (!sarcos::load_data_set(data_dir(), "real", ds, err)) GTEST_SKIP() << err;
  EXPECT_EQ(ds.train.n, 13922);
  EXPECT_EQ(ds.test.n, 5569);
  // README: the 2785 even test rows are training rows; the other 2784 are held out.
  EXPECT_EQ(ds.n_held_out, 2784);
  EXPECT_EQ(ds.held_out[0], 0);
  EXPECT_EQ(ds.held_out[1], 1);
  sarcos::truncate_test(ds, kTestRows);
  EXPECT_EQ(ds.test.n, kTestRows);
  EXPECT_EQ(ds.n_held_out, kTestRows / 2);
}

TEST(SarcosRegression, PaperProtocolFirst3000Rows) {
  sarcos::DataSet ds;
  if (!load(ds)) GTEST_SKIP() << "real SARCOS data not found (set OGPOE_DATA_DIR)";
  sarcos::StreamOptions o;  // the paper: M = 50, lambda = 3.5, batches of 100, gPoE
  o.prequential = true;
  o.all_fusions = false;
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, o);
  print("paper", r);
  const auto& gpoe = r.fusion_scores[0].second;
  EXPECT_EQ(r.fusion_scores[0].first, "gpoe");
  EXPECT_EQ(r.capacity_hits, 0);
  EXPECT_GE(r.K, OGPOE_SARCOS_PAPER_K_MIN);
  EXPECT_LE(r.K, OGPOE_SARCOS_PAPER_K_MAX);
  EXPECT_LT(gpoe.nmse_held[0], OGPOE_SARCOS_PAPER_NMSE_HELD_BOUND);
  EXPECT_LT(r.preq_nmse[0], OGPOE_SARCOS_PAPER_PREQ_NMSE_BOUND);
}

TEST(SarcosRegression, SharedHyperparameterVariantFirst3000Rows) {
  sarcos::DataSet ds;
  if (!load(ds)) GTEST_SKIP() << "real SARCOS data not found (set OGPOE_DATA_DIR)";
  sarcos::StreamOptions o;  // ogpoe-sarcos --variants shared
  o.lambda = 2.0;
  o.shared_hyper_after = 1000;
  o.fusion_nearest = 3;
  o.prequential = true;
  o.all_fusions = false;
  const sarcos::StreamResult r = sarcos::run_m50_r1(ds, o);
  print("shared", r);
  const auto& gpoe = r.fusion_scores[0].second;
  EXPECT_EQ(r.fusion_scores[0].first, "gpoe@3");
  EXPECT_EQ(r.failed_updates, 0);
  EXPECT_GE(r.K, OGPOE_SARCOS_SHARED_K_MIN);
  EXPECT_LE(r.K, OGPOE_SARCOS_SHARED_K_MAX);
  EXPECT_LT(gpoe.nmse_held[0], OGPOE_SARCOS_SHARED_NMSE_HELD_BOUND);
  EXPECT_LT(r.preq_nmse[0], OGPOE_SARCOS_SHARED_PREQ_NMSE_BOUND);
}

}  // namespace
