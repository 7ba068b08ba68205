// tests/consumer/main_header_only.cpp — consumer_header_only: links only ogpoe::lib (header-
// only) and uses a shape that is not precompiled, OgpoeModel<2, 8, 1, 4, 20>, so every member is
// instantiated here. Also checks that the package defines nothing in this translation unit: no
// EIGEN_STACK_ALLOCATION_LIMIT (Eigen's own default, 131072 from Eigen/src/Core/util/Macros.h,
// is fine), no other Eigen configuration macro and no OGPOE_ macro from the compile line.
// Exit 0 on success, 1 with a message on failure.

// Before any #include: whatever is defined now came from the compile line (the usage
// requirements of ogpoe::lib, Eigen3::Eigen or this project's own flags, which set none).
#if defined(EIGEN_STACK_ALLOCATION_LIMIT)
#define CONSUMER_CMDLINE_DEFINE "EIGEN_STACK_ALLOCATION_LIMIT"
#elif defined(EIGEN_RUNTIME_NO_MALLOC) || defined(EIGEN_NO_MALLOC)
#define CONSUMER_CMDLINE_DEFINE "EIGEN_RUNTIME_NO_MALLOC / EIGEN_NO_MALLOC"
#elif defined(EIGEN_MAX_ALIGN_BYTES) || defined(EIGEN_MAX_STATIC_ALIGN_BYTES) || \
    defined(EIGEN_DONT_ALIGN) || defined(EIGEN_DONT_ALIGN_STATICALLY) ||         \
    defined(EIGEN_DONT_VECTORIZE) || defined(EIGEN_UNALIGNED_VECTORIZE)
#define CONSUMER_CMDLINE_DEFINE "an Eigen alignment / vectorisation macro"
#elif defined(EIGEN_DEFAULT_DENSE_INDEX_TYPE) || defined(EIGEN_NO_DEBUG) || \
    defined(EIGEN_INITIALIZE_MATRICES_BY_ZERO) || defined(EIGEN_INITIALIZE_MATRICES_BY_NAN)
#define CONSUMER_CMDLINE_DEFINE "an Eigen configuration macro"
#elif defined(OGPOE_PREFIX) || defined(OGPOE_TOY_RMSE_BOUND) || defined(OGPOE_LIB_ONLY)
#define CONSUMER_CMDLINE_DEFINE "an OGPOE_ macro"
#endif

#include <cmath>
#include <cstdio>
#include <vector>

#include "common.hpp"
#include "ogpoe/ogpoe_model.hpp"

#if !defined(EIGEN_STACK_ALLOCATION_LIMIT) || EIGEN_STACK_ALLOCATION_LIMIT != 131072
#define CONSUMER_LIMIT_CHANGED 1
#endif

namespace {

constexpr const char* kProgram = "consumer_header_only";
constexpr int kBatch = 20;
constexpr int kBatches = 15;
constexpr double kRmseBound = 0.08;  // f in [-1, 1], noise std 0.029; measured 0.023
using Model = ogpoe::OgpoeModel<2, 8, 1, 4, 20>;
Model g_model;

double target(double a, double b) {
  return std::sin(a) * std::cos(0.5 * b);
}

}  // namespace

int main() {
  using consumer::fail;
#ifdef CONSUMER_CMDLINE_DEFINE
  std::fprintf(stderr, "%s: %s is defined on the compile line\n", kProgram,
               CONSUMER_CMDLINE_DEFINE);
  return fail(kProgram, "the package defines macros in its consumers' code");
#endif
#ifdef CONSUMER_LIMIT_CHANGED
  return fail(kProgram, "EIGEN_STACK_ALLOCATION_LIMIT is not Eigen's default 131072");
#endif
  std::printf("%s: EIGEN_STACK_ALLOCATION_LIMIT = %d (Eigen's default); no package defines\n",
              kProgram, EIGEN_STACK_ALLOCATION_LIMIT);

  Model::Config config = Model::Config::paper();
  config.lambda = 1.5;
  config.input_scale.setConstant(1.5);
  if (g_model.configure(config) != ogpoe::Status::Ok) return fail(kProgram, "configure()");
  consumer::Lcg rng{7u};
  std::vector<double> X(2 * kBatch), Y(kBatch);
  for (int b = 0; b < kBatches; ++b) {
    for (int i = 0; i < kBatch; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      X[2 * k] = 2.5 * rng.next();
      X[2 * k + 1] = 2.5 * rng.next();
      Y[k] = target(X[2 * k], X[2 * k + 1]) + 0.05 * rng.next();
    }
    const ogpoe::Status st = g_model.add_batch(X.data(), Y.data(), kBatch);
    if (st != ogpoe::Status::Ok) {
      std::fprintf(stderr, "%s: batch %d: %s\n", kProgram, b, ogpoe::to_string(st));
      return fail(kProgram, "add_batch()");
    }
  }
  double se = 0.0;
  int n = 0;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 10; ++j, ++n) {
      const double x[2] = {-2.0 + 0.4 * i, -2.0 + 0.4 * j};
      const double mean = g_model.predict(x).mean(0);
      if (!std::isfinite(mean)) return fail(kProgram, "non-finite prediction");
      se += (mean - target(x[0], x[1])) * (mean - target(x[0], x[1]));
    }
  }
  const double rmse = std::sqrt(se / n);
  std::printf("%s: OgpoeModel<2, 8, 1, 4, 20>: %d experts, test RMSE %.4f (bound %.2f)\n", kProgram,
              g_model.experts(), rmse, kRmseBound);
  if (!(rmse < kRmseBound)) return fail(kProgram, "RMSE above the bound");
  std::printf("%s: passed\n", kProgram);
  return 0;
}
