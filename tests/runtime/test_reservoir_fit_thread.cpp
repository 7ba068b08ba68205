// The deferred reservoir fit on another thread while the model goes on learning: the claim of
// lib/include/ogpoe/sparse_gp/reservoir_fit.hpp that run() touches nothing but its workspace, so
// a robot can fit theta beside the training thread. ThreadSanitizer (`scripts/test.sh tsan -L
// runtime`) checks the claim: it reports any access of the fitting thread and the training thread
// to the same memory that join() does not order, whether or not the two overlapped in time.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"

namespace {

using Model = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;
// 800 samples and 100 rows: under ThreadSanitizer a 400-row fit alone takes tens of seconds.
constexpr int kB = 20, kSamples = 800;

TEST(ReservoirFitThread, FitsOnAnotherThreadWhileTheModelLearns) {
  // sinc(x) + noise at random x in [-4, 4]: a stream that revisits its regions.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-4.0, 4.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  auto sinc = [](double x) { return x == 0.0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x); };
  std::vector<double> x(kSamples), y(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    x[static_cast<std::size_t>(i)] = ux(rng);
    y[static_cast<std::size_t>(i)] = sinc(x[static_cast<std::size_t>(i)]) + noise(rng);
  }
  static Model model;
  static Model::HyperFit workspace;
  model.attach_hyper_fit(&workspace);
  Model::Config c = Model::Config::paper();
  c.lambda = 0.5;
  c.input_scale(0) = 2.3;
  c.fit.signal_variance_lower = 0.01;
  c.shared_hyper_after_samples = 100;
  c.shared_hyper_from_reservoir = true;
  c.reservoir_rows = 100;
  c.reservoir_fit_deferred = true;
  ASSERT_EQ(model.configure(c), ogpoe::Status::Ok);

  // Each fit gets two batches beside it (learnt while the fitting thread runs), then the training
  // thread waits for it (a robot would poll instead; a fit that outlasts the stream is timing, not
  // what is tested here) and adopts the result.
  std::thread fitter;
  int fits = 0, beside = 0;
  for (int b = 0; b < kSamples / kB; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(&x[static_cast<std::size_t>(b * kB)],
                              &y[static_cast<std::size_t>(b * kB)], kB, &rep),
              ogpoe::Status::Ok);
    if (fitter.joinable()) {
      EXPECT_FALSE(rep.hyper_fit_requested) << "a second request while one is outstanding";
      if (++beside == 2) {
        fitter.join();
        ASSERT_EQ(model.adopt_hyper_fit(), ogpoe::Status::Ok);
        ++fits;
      }
    }
    if (rep.hyper_fit_requested) {
      beside = 0;
      fitter = std::thread([&] { workspace.run(); });
    }
  }
  if (fitter.joinable()) {
    fitter.join();
    ASSERT_EQ(model.adopt_hyper_fit(), ogpoe::Status::Ok);
    ++fits;
  }
  // W = 100 and its doublings within 800 samples: 100, 200 and 400.
  EXPECT_EQ(fits, 3);
  EXPECT_EQ(model.failed_updates(), 0);
  double se = 0.0;
  for (int i = 0; i <= 80; ++i) {
    const double xq = -4.0 + 0.1 * i;
    const double m = model.predict(&xq).mean(0);
    ASSERT_TRUE(std::isfinite(m));
    se += (m - sinc(xq)) * (m - sinc(xq));
  }
  const double rmse = std::sqrt(se / 81.0);
  std::printf("%d fits; RMSE against sinc %.4f\n", fits, rmse);
  EXPECT_LT(rmse, 0.04);  // measured 0.0164 (2026-12-21)
}

}  // namespace
