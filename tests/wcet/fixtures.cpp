// Deterministic models for the WCET harness, the callgrind probe and the memory tests. A
// counter-based generator (splitmix64) keeps every run, host or qemu, on identical data.
#include <cmath>
#include <cstdint>

#include "wcet_shapes.hpp"

namespace ogpoe::wcet {
namespace {

constexpr double kSpacing = 3.0;  // centre spacing: > lambda + the batch diameter (so one expert
constexpr double kSpread = 0.1;   // per batch); |x - x'| <= 2 kSpread sqrt(D) < lambda = 1

double uniform(std::uint64_t key) noexcept {
  std::uint64_t z = key + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53 * 2.0 - 1.0;  // [-1, 1)
}

template <int D, int R>
void make_batch(int k, unsigned seed, double* X, double* Y) noexcept {
  for (int i = 0; i < kBatch; ++i) {
    double* x = X + i * D;
    double s = 0.0;
    for (int d = 0; d < D; ++d) {
      const std::uint64_t key = (static_cast<std::uint64_t>(seed) << 40) ^
                                (static_cast<std::uint64_t>(k) << 24) ^
                                static_cast<std::uint64_t>(i * D + d);
      x[d] = (d == 0 ? kSpacing * k : 0.0) + kSpread * uniform(key);
      s += x[d];
    }
    for (int r = 0; r < R; ++r)
      Y[i * R + r] = std::sin(x[0] + r) + 0.3 * std::cos(s * (1.0 + r)) +
                     0.01 * uniform(0x5eedull ^ static_cast<std::uint64_t>(i * R + r + 7 * k));
  }
}

template <int D, int R>
void make_queries(double* X, int count) noexcept {
  for (int q = 0; q < count; ++q) {
    const int k = q % kMaxExperts;
    for (int d = 0; d < D; ++d)
      X[q * D + d] = (d == 0 ? kSpacing * k : 0.0) +
                     1.5 * kSpread * uniform(0xabcdull ^ static_cast<std::uint64_t>(q * D + d));
  }
}

template <class Model>
Status build(Model& model, int max_iterations) noexcept {
  constexpr int D = Model::kInputDim, R = Model::kOutputDim;
  typename Model::Config c = Model::Config::paper();
  c.lambda = 1.0;
  c.max_experts = kMaxExperts;
  c.fit.max_iterations = max_iterations;
  c.fit.max_evaluations = 2 * max_iterations;
  Status st = model.configure(c);
  if (st != Status::Ok) return st;
  static double X[D * kBatch];
  static double Y[R * kBatch];
  for (int k = 0; k < kMaxExperts; ++k) {
    make_batch<D, R>(k, 1, X, Y);
    st = model.add_batch(X, Y, kBatch);
    if (st != Status::Ok) return st;
  }
  return model.experts() == kMaxExperts ? Status::Ok : Status::InvalidArgument;
}

}  // namespace

Status build_sarcos_model(SarcosModel& model, int max_iterations) noexcept {
  return build(model, max_iterations);
}
Status build_ctr_model(CtrModel& model, int max_iterations) noexcept {
  return build(model, max_iterations);
}
void sarcos_queries(double* X, int count) noexcept {
  make_queries<kSarcosD, kSarcosR>(X, count);
}
void ctr_queries(double* X, int count) noexcept {
  make_queries<kCtrD, kCtrR>(X, count);
}
void sarcos_batch(int k, unsigned seed, double* X, double* Y) noexcept {
  make_batch<kSarcosD, kSarcosR>(k, seed, X, Y);
}

Status prepare_online_bound(const SarcosModel& model, SarcosBound& bound) noexcept {
  static double X[kSarcosD * kBatch];
  static double Y[kSarcosR * kBatch];
  sarcos_batch(0, 2, X, Y);
  const Status st = bound.set_batch(X, Y, kBatch);
  if (st != Status::Ok) return st;
  const SarcosExpert& e = model.expert(0);
  if (!e.has_posterior) return Status::InvalidArgument;
  bound.set_old_posterior(e.Z, e.P, e.H, e.const_term);
  return Status::Ok;
}

}  // namespace ogpoe::wcet
