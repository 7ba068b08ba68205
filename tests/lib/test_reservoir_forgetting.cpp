// The reservoir under forgetting (docs/model.md, "The reservoir under forgetting"): with
// forgetting gamma < 1 the reservoir is the window of the latest 4 / (1 - gamma) samples, so the
// reservoir fits and the global expert forget a changed map as the experts do; with gamma = 1 it
// stays the uniform sample of the whole stream. A 2-D map that steps by +1 halfway through.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/2x20x1x200.hpp"  // the precompiled shape: not instantiated here

namespace {

using ogpoe::Status;
using Model = ogpoe::OgpoeModel<2, 20, 1, 512, 200>;

double map(const double* x, bool stepped) {
  return std::sin(1.3 * x[0]) * std::cos(0.7 * x[1]) + (stepped ? 1.0 : 0.0);
}

// n samples uniform on [-2.5, 2.5]^2 (noise sd 0.05); the map steps after `step` samples.
struct Stream {
  std::vector<double> x, y;
  Stream(int n, int step) {
    std::mt19937 gen(5);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (int i = 0; i < n; ++i) {
      const double p[2] = {u(gen), u(gen)};
      x.insert(x.end(), p, p + 2);
      y.push_back(map(p, i >= step) + noise(gen));
    }
  }
};

void train(Model& m, Model::HyperFit& fit, const Model::Config& c, const Stream& s, int from,
           int to) {
  if (from == 0) {
    m.attach_hyper_fit(&fit);
    ASSERT_EQ(m.configure(c), Status::Ok);
  }
  for (int b = from; b < to; b += 20) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(m.add_batch(s.x.data() + 2 * b, s.y.data() + b, 20, &rep), Status::Ok);
    if (rep.hyper_fit_requested) {
      ASSERT_EQ(fit.run(), Status::Ok);
      ASSERT_EQ(m.adopt_hyper_fit(), Status::Ok);
    }
  }
}

// RMSE of the global expert alone against the stepped map on a grid.
double global_rmse(const Model& m) {
  double se = 0.0;
  int n = 0;
  for (double a = -2.0; a <= 2.0; a += 0.5)
    for (double b = -2.0; b <= 2.0; b += 0.5) {
      const double x[2] = {a, b};
      const double e = m.predict_global(x).mean(0) - map(x, true);
      se += e * e;
      ++n;
    }
  return std::sqrt(se / n);
}

}  // namespace

TEST(ReservoirUnderForgetting, TheGlobalExpertFollowsAChangedMap) {
  const Stream s(1200, 600);
  static Model forgetting, remembering;
  static Model::HyperFit fit;
  Model::Config c{};
  c.fit.forgetting = 0.98;  // the experts' memory: 50 samples; the window: 200
  train(forgetting, fit, c, s, 0, 1200);
  train(remembering, fit, Model::Config{}, s, 0, 1200);
  ASSERT_TRUE(forgetting.global_expert().active());
  ASSERT_TRUE(remembering.global_expert().active());
  const double f = global_rmse(forgetting), r = global_rmse(remembering);
  std::printf("global expert RMSE against the stepped map: forgetting %.3f, remembering %.3f\n", f,
              r);
  // Remembering, half of the uniform sample still holds the old map (an offset of about 0.5).
  EXPECT_GT(r, 0.3);
  EXPECT_LT(f, 0.15);
}

TEST(ReservoirUnderForgetting, TheWindowIsSerialisedAndAResumedModelContinuesIdentically) {
  const Stream s(800, 400);
  static Model a, b;
  static Model::HyperFit fit_a, fit_b;
  Model::Config c{};
  c.fit.forgetting = 0.95;  // a window of 80 rows (of the 400 the shape has)
  train(a, fit_a, c, s, 0, 500);
  std::vector<std::uint8_t> blob(a.serialized_size());
  ASSERT_EQ(a.serialize(blob.data(), blob.size()), blob.size());
  b.attach_hyper_fit(&fit_b);
  ASSERT_EQ(b.deserialize(blob.data(), blob.size()), Status::Ok);
  train(a, fit_a, c, s, 500, 800);
  train(b, fit_b, c, s, 500, 800);
  for (double v = -2.0; v <= 2.0; v += 0.25) {
    const double x[2] = {v, -0.5 * v};
    EXPECT_EQ(a.predict(x).mean(0), b.predict(x).mean(0));
    EXPECT_EQ(a.predict_global(x).mean(0), b.predict_global(x).mean(0));
  }
}
