// The global expert (sparse_gp/global_expert.hpp, docs/math.md 8) against dense math: Titsias'
// SGPR posterior with the expert's own Z at the production jitter, the exact GP when Z = X, the
// failure paths; and in the model: the default configuration has it after the first reservoir
// fit, the paper's never, the snapshot predicts as the model, and a blob carries it.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "ogpoe/model/crc32.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/2x20x1x200.hpp"
#include "ogpoe/sparse_gp/global_expert.hpp"

namespace {

using ogpoe::GpHyperparameters;
using ogpoe::Status;
constexpr int kD = 2;
constexpr int kG = 16;
constexpr int kN = 64;
using Builder = ogpoe::GlobalExpertBuilder<kD, kG, 1, kN>;
using Global = ogpoe::GlobalPredictor<kD, kG, 1>;

GpHyperparameters<kD> theta(double sf2, double l0, double l1, double sn2) {
  GpHyperparameters<kD> h;
  h.kernel.log_sf2 = std::log(sf2);
  h.kernel.log_ell << std::log(l0), std::log(l1);
  h.log_sn2 = std::log(sn2);
  return h;
}

struct Rows {
  Eigen::MatrixXd X;  // D x n
  Eigen::VectorXd y;
};

Rows rows(int n, unsigned seed, double spread = 2.0) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  std::normal_distribution<double> noise(0.0, 0.1);
  Rows r{Eigen::MatrixXd(kD, n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    r.X(0, i) = u(gen);
    r.X(1, i) = u(gen);
    r.y(i) = std::sin(1.3 * r.X(0, i)) * std::cos(0.7 * r.X(1, i)) + noise(gen);
  }
  return r;
}

Eigen::MatrixXd kernel(const GpHyperparameters<kD>& h, const Eigen::MatrixXd& A,
                       const Eigen::MatrixXd& B) {
  Eigen::MatrixXd K(A.cols(), B.cols());
  for (int i = 0; i < A.cols(); ++i)
    for (int j = 0; j < B.cols(); ++j) K(i, j) = h.kernel(A.col(i), B.col(j));
  return K;
}

// Titsias' posterior at Xs with inducing inputs Z and K_uu + jitter sf2 I (docs/math.md G1-G6).
void sgpr(const GpHyperparameters<kD>& h, const Eigen::MatrixXd& Z, const Rows& d,
          const Eigen::MatrixXd& Xs, double jitter, Eigen::VectorXd& mean, Eigen::VectorXd& var) {
  const double sf2 = std::exp(h.kernel.log_sf2), sn2 = std::exp(h.log_sn2);
  Eigen::MatrixXd Kuu = kernel(h, Z, Z);
  Kuu.diagonal().array() += jitter * sf2;
  const Eigen::MatrixXd Kuf = kernel(h, Z, d.X), Kus = kernel(h, Z, Xs);
  const Eigen::MatrixXd A = Kuu + Kuf * Kuf.transpose() / sn2;
  const Eigen::LLT<Eigen::MatrixXd> la(A), lu(Kuu);
  mean = Kus.transpose() * la.solve(Kuf * d.y) / sn2;
  var = (sf2 - (Kus.array() * lu.solve(Kus).array()).colwise().sum() +
         (Kus.array() * la.solve(Kus).array()).colwise().sum())
            .transpose();
}

// Z in input units from the cache's (diag(1/l) Z)'.
Eigen::MatrixXd inducing(const Global& g) {
  Eigen::MatrixXd Z(kD, g.count);
  for (int j = 0; j < g.count; ++j)
    for (int d = 0; d < kD; ++d) Z(d, j) = g.Zt_scaled[d * kG + j] * std::exp(g.log_ell[d]);
  return Z;
}

void expect_matches(const Global& g, const Eigen::MatrixXd& Xs, const Eigen::VectorXd& mean,
                    const Eigen::VectorXd& var, double tol) {
  for (int i = 0; i < Xs.cols(); ++i) {
    const Eigen::Matrix<double, kD, 1> x = Xs.col(i);
    const auto p = g.predict(x);
    EXPECT_NEAR(p.mean(0), mean(i), tol * (1.0 + std::fabs(mean(i)))) << "point " << i;
    EXPECT_NEAR(p.latent_variance, var(i), tol * g.signal_variance) << "point " << i;
  }
}

TEST(GlobalExpert, EqualsTitsiasSgprWithItsInducingInputsAtTheProductionJitter) {
  const auto h = theta(0.8, 0.9, 1.4, 0.01);
  const Rows d = rows(50, 1);
  static Builder b;
  Global g;
  ASSERT_EQ(b.build(h, d.X.data(), d.y.data(), 50, 1e-6, g), Status::Ok);
  EXPECT_EQ(g.count, kG);  // 50 spread rows: every slot carries variance
  const Rows test = rows(40, 2, 3.0);
  Eigen::VectorXd mean, var;
  sgpr(h, inducing(g), d, test.X, 1e-6, mean, var);
  expect_matches(g, test.X, mean, var, 1e-9);
}

TEST(GlobalExpert, InducingInputsAtTheDataGiveTheExactGp) {
  const auto h = theta(1.0, 0.5, 0.5, 0.05);
  Rows d = rows(12, 5);
  for (int i = 0; i < 12; ++i) d.X.col(i) << -2.5 + 0.45 * i, 2.0 - 0.35 * i;  // 12 apart
  static Builder b;
  Global g;
  ASSERT_EQ(b.build(h, d.X.data(), d.y.data(), 12, 0.0, g), Status::Ok);
  ASSERT_EQ(g.count, 12);  // Z = X
  const Rows test = rows(30, 6, 3.0);
  const double sn2 = 0.05;
  Eigen::MatrixXd K = kernel(h, d.X, d.X);
  K.diagonal().array() += sn2;
  const Eigen::LLT<Eigen::MatrixXd> lk(K);
  const Eigen::MatrixXd Ks = kernel(h, d.X, test.X);
  const Eigen::VectorXd mean = Ks.transpose() * lk.solve(d.y);
  const Eigen::VectorXd var =
      (1.0 - (Ks.array() * lk.solve(Ks).array()).colwise().sum()).transpose();
  expect_matches(g, test.X, mean, var, 1e-8);
}

TEST(GlobalExpert, FarFromTheDataItIsThePrior) {
  const auto h = theta(0.6, 0.5, 0.5, 0.01);
  const Rows d = rows(30, 7);
  static Builder b;
  Global g;
  ASSERT_EQ(b.build(h, d.X.data(), d.y.data(), 30, 1e-6, g), Status::Ok);
  const Eigen::Matrix<double, kD, 1> far(40.0, -40.0);
  const auto p = g.predict(far);
  EXPECT_NEAR(p.latent_variance, 0.6, 1e-12);
  EXPECT_NEAR(p.mean(0), 0.0, 1e-12);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Matrix<double, kD, 1> x = d.X.col(i);
    EXPECT_GT(g.predict(x).latent_variance, 0.0);
  }
}

TEST(GlobalExpert, AFailedBuildLeavesTheCacheAsItWas) {
  const auto h = theta(0.8, 0.9, 1.4, 0.01);
  Rows d = rows(40, 8);
  static Builder b;
  Global g;
  ASSERT_EQ(b.build(h, d.X.data(), d.y.data(), 30, 1e-6, g), Status::Ok);
  const Eigen::Matrix<double, kD, 1> x(0.3, -0.2);
  const auto before = g.predict(x);
  auto nan_theta = h;
  nan_theta.log_sn2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(b.build(nan_theta, d.X.data(), d.y.data(), 30, 1e-6, g), Status::InvalidArgument);
  EXPECT_EQ(b.build(h, d.X.data(), d.y.data(), kN + 1, 1e-6, g), Status::InvalidArgument);
  d.y(7) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(b.build(h, d.X.data(), d.y.data(), 30, 1e-6, g), Status::InvalidArgument);
  const auto after = g.predict(x);
  EXPECT_EQ(after.mean(0), before.mean(0));
  EXPECT_EQ(after.latent_variance, before.latent_variance);
}

// --- In the model (the 2-D shape the library ships).
using Model2 = ogpoe::OgpoeModel<2, 20, 1, 512, 200>;

struct Stream2 {
  std::vector<double> x, y;
  explicit Stream2(int n) {
    const Rows r = rows(n, 11, 2.5);
    x.assign(r.X.data(), r.X.data() + 2 * n);
    y.assign(r.y.data(), r.y.data() + n);
  }
};

void train(Model2& m, Model2::HyperFit& fit, const Model2::Config& c, const Stream2& s, int n) {
  m.attach_hyper_fit(&fit);
  ASSERT_EQ(m.configure(c), Status::Ok);
  for (int b = 0; b * 20 < n; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(m.add_batch(s.x.data() + 40 * b, s.y.data() + 20 * b, 20, &rep), Status::Ok);
    if (rep.hyper_fit_requested) {
      ASSERT_EQ(fit.run(), Status::Ok);
      ASSERT_EQ(m.adopt_hyper_fit(), Status::Ok);
    }
  }
}

TEST(GlobalExpertInModel, TheDefaultHasItFromTheFirstFitAndThePaperNever) {
  const Stream2 s(400);
  static Model2 model, paper, off;
  static Model2::HyperFit fit;
  train(model, fit, Model2::Config{}, s, 400);
  ASSERT_TRUE(model.global_expert().active());
  EXPECT_LE(model.global_expert().count, Model2::kGlobalInducing);
  Model2::Config c = Model2::Config{};
  c.global_expert = false;
  train(off, fit, c, s, 400);
  EXPECT_FALSE(off.global_expert().active());
  Model2::Config p = Model2::Config::paper();
  p.lambda = 1.0;
  ASSERT_EQ(paper.configure(p), Status::Ok);
  for (int b = 0; b < 5; ++b)
    ASSERT_EQ(paper.add_batch(s.x.data() + 40 * b, s.y.data() + 20 * b, 20), Status::Ok);
  EXPECT_FALSE(paper.global_expert().active());
  // The global expert takes part in the fusion: with it the prediction differs.
  const double x[2] = {0.4, -1.1};
  EXPECT_NE(model.predict(x).mean(0), off.predict(x).mean(0));
  const auto g = model.predict_global(x);
  EXPECT_TRUE(std::isfinite(g.mean(0)) && g.latent_variance > 0.0);
}

// Between fits (at W = 100 samples in 2-D and each doubling) the global expert is rebuilt every
// W / 4 samples under its theta on the reservoir as it then is.
TEST(GlobalExpertInModel, ItIsRebuiltBetweenFitsUnderItsTheta) {
  const Stream2 s(400);
  static Model2 model;
  static Model2::HyperFit fit;
  model.attach_hyper_fit(&fit);
  const Model2::Config c{};
  EXPECT_EQ(c.global_rebuild_samples, 25);
  ASSERT_EQ(model.configure(c), Status::Ok);
  int fits = 0, rebuilds = 0, rebuilds_that_kept_theta = 0;
  for (int b = 0; b < 20; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(s.x.data() + 40 * b, s.y.data() + 20 * b, 20, &rep), Status::Ok);
    if (!rep.hyper_fit_requested) continue;
    const bool rebuild = fit.global_only();
    const Model2::GlobalCache before = model.global_expert();
    ASSERT_EQ(fit.run(), Status::Ok);
    ASSERT_EQ(model.adopt_hyper_fit(), Status::Ok);
    const Model2::GlobalCache& after = model.global_expert();
    ASSERT_TRUE(after.active());
    if (!rebuild) {
      ++fits;
      continue;
    }
    ++rebuilds;
    if (after.log_sf2 == before.log_sf2 && after.log_sn2 == before.log_sn2 &&
        after.log_ell[0] == before.log_ell[0] && after.alpha[0] != before.alpha[0])
      ++rebuilds_that_kept_theta;
  }
  EXPECT_EQ(fits, 2);  // at 100 and 200 samples seen (the next at 400, after the stream)
  EXPECT_GE(rebuilds, 5);
  EXPECT_EQ(rebuilds_that_kept_theta, rebuilds);
}

TEST(GlobalExpertInModel, SnapshotAndBlobCarryIt) {
  const Stream2 s(400);
  static Model2 model, copy;
  static Model2::HyperFit fit;
  train(model, fit, Model2::Config{}, s, 400);
  ASSERT_TRUE(model.global_expert().active());
  static Model2::Snapshot snap;
  model.export_snapshot(snap);
  std::vector<std::uint8_t> blob(model.serialized_size());
  ASSERT_EQ(model.serialize(blob.data(), blob.size()), blob.size());
  copy.attach_hyper_fit(&fit);
  ASSERT_EQ(copy.deserialize(blob.data(), blob.size()), Status::Ok);
  EXPECT_EQ(copy.global_expert().count, model.global_expert().count);
  std::vector<std::uint8_t> again(copy.serialized_size());
  ASSERT_EQ(copy.serialize(again.data(), again.size()), again.size());
  EXPECT_EQ(again, blob);
  for (double a = -2.0; a <= 2.0; a += 0.5) {
    const double x[2] = {a, 0.5 * a};
    double m = 0.0, v = 0.0;
    ASSERT_TRUE(snap.predict(x, &m, &v));
    EXPECT_EQ(m, model.predict(x).mean(0));
    EXPECT_EQ(v, model.predict(x).variance());
    EXPECT_EQ(copy.predict(x).mean(0), model.predict(x).mean(0));
  }
  // A global count above the capacity behind a valid CRC is rejected, the copy unchanged. The
  // count is followed by log sf2, log sn2, log l (D), Z / l (m D), alpha (m) and C (m (m + 1) / 2).
  const std::size_t m = static_cast<std::size_t>(model.global_expert().count);
  const std::size_t tail = 8 * (2 + 2 + m * 2 + m + m * (m + 1) / 2) + 4;
  std::vector<std::uint8_t> bad = blob;
  const std::size_t at = bad.size() - tail - 4;
  std::int32_t count = 0;
  std::memcpy(&count, bad.data() + at, 4);  // little-endian host (x86-64, aarch64)
  ASSERT_EQ(count, static_cast<std::int32_t>(m));
  const std::int32_t too_many = Model2::kGlobalInducing + 1;
  std::memcpy(bad.data() + at, &too_many, 4);
  ogpoe::wire::Writer w{bad.data(), bad.size() - 4};
  w.u32(ogpoe::crc32(bad.data(), w.pos));
  EXPECT_EQ(copy.deserialize(bad.data(), bad.size()), Status::CorruptData);
  EXPECT_EQ(copy.global_expert().count, model.global_expert().count);
}

}  // namespace
