// tests/consumer: what both consumer programs share — a deterministic sinc stream (no <random>:
// the same numbers with every standard library) and a pass/fail reporter.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace consumer {

inline double sinc(double x) {
  constexpr double kPi = 3.14159265358979323846;
  return std::fabs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
}

/// Uniform in [-1, 1) from a 64-bit LCG (Knuth's MMIX constants).
struct Lcg {
  std::uint64_t state;
  double next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
};

inline int fail(const char* program, const char* what) {
  std::fprintf(stderr, "%s: FAILED: %s\n", program, what);
  return 1;
}

}  // namespace consumer
