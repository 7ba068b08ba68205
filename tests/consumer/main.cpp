// tests/consumer/main.cpp — consumer_shapes: links ogpoe::shapes and uses its precompiled
// OgpoeModel<1, 10, 1, 32, 200> (ogpoe/shapes/1x10x1x200.hpp declares it extern, so this file
// compiles none of the model's members; a missing shape in the archive fails the link).
// Learns a sinc stream (400 samples on [-4, 4] left to right, uniform noise of +-0.1, batches of
// 20, lambda 0.5), checks the RMSE against the noise-free sinc on a test grid, and checks that
// the model serialises and deserialises into a second model with bit-identical predictions; then
// the same stream in the default configuration (OgpoeConfig{}, its fit workspace attached).
// Exit 0 on success, 1 with a message on failure.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "common.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"

namespace {

constexpr const char* kProgram = "consumer_shapes";
constexpr int kTrain = 400;
constexpr int kBatch = 20;
constexpr int kTest = 161;                  // x = -4, -3.95, ..., 4
constexpr double kRmseBound = 0.05;         // noise std 0.058; measured 0.013
constexpr double kRmseBoundDefault = 0.05;  // measured 0.014 (2026-12-21)
using Model = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;

// Models are large (fixed capacity, nothing allocated): static storage, not the stack.
Model g_model;
Model g_loaded;
Model g_default;
Model::HyperFit g_fit;  // the default configuration's reservoir-fit workspace (2.6 MB)

}  // namespace

int main() {
  using consumer::fail;
  static_assert(Model::kMaxExperts == 32 && Model::kMaxBatch == 200, "the precompiled shape");
  std::printf("%s: sizeof(OgpoeModel<1, 10, 1, 32, 200>) = %zu bytes\n", kProgram, sizeof(Model));

  Model::Config config = Model::Config::paper();
  config.lambda = 0.5;
  config.input_scale(0) = 2.3;  // about the inputs' standard deviation
  config.fit.signal_variance_lower = 0.05;
  if (g_model.configure(config) != ogpoe::Status::Ok) return fail(kProgram, "configure()");

  consumer::Lcg rng{20240607u};
  std::vector<double> x(kTrain), y(kTrain);
  for (int i = 0; i < kTrain; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    x[k] = -4.0 + 8.0 * (i + 0.5 + 0.4 * rng.next()) / kTrain;  // sorted, jittered
    y[k] = consumer::sinc(x[k]) + 0.1 * rng.next();
  }
  for (int b = 0; b < kTrain / kBatch; ++b) {
    const std::size_t off = static_cast<std::size_t>(b * kBatch);
    const ogpoe::Status st = g_model.add_batch(&x[off], &y[off], kBatch);
    if (st != ogpoe::Status::Ok) {
      std::fprintf(stderr, "%s: batch %d: %s\n", kProgram, b, ogpoe::to_string(st));
      return fail(kProgram, "add_batch()");
    }
  }
  // A consumer compiled for another Eigen alignment than the archive (-march) sees the archive's
  // writes at other offsets: samples() then stays 0 although every add_batch returned Ok.
  if (g_model.samples() != kTrain || g_model.experts() < 2 || g_model.capacity_hits() != 0) {
    std::fprintf(stderr, "%s: samples %lld (expected %d), experts %d, capacity hits %lld\n",
                 kProgram, static_cast<long long>(g_model.samples()), kTrain, g_model.experts(),
                 static_cast<long long>(g_model.capacity_hits()));
    return fail(kProgram,
                "unexpected model state after learning (an ABI mismatch with the archive?)");
  }

  double se = 0.0;
  for (int i = 0; i < kTest; ++i) {
    const double xt = -4.0 + 8.0 * i / (kTest - 1);
    const double mean = g_model.predict(&xt).mean(0);
    if (!std::isfinite(mean)) return fail(kProgram, "non-finite prediction");
    se += (mean - consumer::sinc(xt)) * (mean - consumer::sinc(xt));
  }
  const double rmse = std::sqrt(se / kTest);
  std::printf("%s: %d experts, test RMSE %.4f (bound %.2f)\n", kProgram, g_model.experts(), rmse,
              kRmseBound);
  if (!(rmse < kRmseBound)) return fail(kProgram, "RMSE above the bound");

  // Serialise, deserialise into a second model, compare predictions and a second serialisation.
  const std::size_t size = g_model.serialized_size();
  std::vector<std::uint8_t> blob(size), again(size);
  if (size == 0 || g_model.serialize(blob.data(), blob.size()) != size)
    return fail(kProgram, "serialize()");
  // The prediction settings that are not serialised (fusion_nearest, the mean function) are the
  // loading model's: configure it as the writer was, then load.
  if (g_loaded.configure(config) != ogpoe::Status::Ok ||
      g_loaded.deserialize(blob.data(), blob.size()) != ogpoe::Status::Ok)
    return fail(kProgram, "deserialize()");
  if (g_loaded.experts() != g_model.experts() || g_loaded.samples() != g_model.samples())
    return fail(kProgram, "the loaded model has other experts or counters");
  for (int i = 0; i < kTest; ++i) {
    const double xt = -4.0 + 8.0 * i / (kTest - 1);
    const Model::Prediction a = g_model.predict(&xt), b = g_loaded.predict(&xt);
    if (a.mean(0) != b.mean(0) || a.latent_variance != b.latent_variance ||
        a.noise_variance != b.noise_variance)
      return fail(kProgram, "the deserialised model predicts differently");
  }
  if (g_loaded.serialized_size() != size ||
      g_loaded.serialize(again.data(), again.size()) != size ||
      std::memcmp(blob.data(), again.data(), size) != 0)
    return fail(kProgram, "the deserialised model serialises differently");
  std::printf("%s: serialised %zu bytes; the deserialised model predicts identically\n", kProgram,
              size);

  // The default configuration (OgpoeConfig{}): only the input scaling is set. It needs the
  // reservoir fit's workspace, and its fits are deferred: served here, right after the batch.
  Model::Config defaults;
  defaults.input_scale(0) = 2.3;
  if (g_default.add_batch(&x[0], &y[0], kBatch) != ogpoe::Status::InvalidArgument)
    return fail(kProgram, "the default configuration learnt without its fit workspace");
  g_default.attach_hyper_fit(&g_fit);
  if (g_default.configure(defaults) != ogpoe::Status::Ok)
    return fail(kProgram, "configure() of the default configuration");
  int fits = 0;
  for (int b = 0; b < kTrain / kBatch; ++b) {
    const std::size_t off = static_cast<std::size_t>(b * kBatch);
    ogpoe::BatchReport report;
    if (g_default.add_batch(&x[off], &y[off], kBatch, &report) != ogpoe::Status::Ok)
      return fail(kProgram, "add_batch() in the default configuration");
    if (report.hyper_fit_requested) {
      if (g_fit.run() != ogpoe::Status::Ok || g_default.adopt_hyper_fit() != ogpoe::Status::Ok)
        return fail(kProgram, "the reservoir fit");
      ++fits;
    }
  }
  se = 0.0;
  for (int i = 0; i < kTest; ++i) {
    const double xt = -4.0 + 8.0 * i / (kTest - 1);
    const double mean = g_default.predict(&xt).mean(0);
    if (!std::isfinite(mean)) return fail(kProgram, "non-finite prediction (default)");
    se += (mean - consumer::sinc(xt)) * (mean - consumer::sinc(xt));
  }
  const double rmse_default = std::sqrt(se / kTest);
  std::printf(
      "%s: default configuration: %d experts, %d reservoir fits, test RMSE %.4f (bound "
      "%.2f)\n",
      kProgram, g_default.experts(), fits, rmse_default, kRmseBoundDefault);
  if (fits < 1 || !(rmse_default < kRmseBoundDefault))
    return fail(kProgram, "the default configuration's RMSE above the bound");
  std::printf("%s: passed\n", kProgram);
  return 0;
}
