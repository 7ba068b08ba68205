// The 1-D toy stream of the OGPoE paper (Section IV-A, Fig. 2): y = sinc(x) + eps,
// eps ~ N(0, 0.04) (variance 0.04), 500 samples on [-4, 4] without the gap [-0.5, 0], sorted left
// to right; the test set is the noise-free sinc on 1,000 equally spaced points of [-5, 5].
// sinc is numpy's normalised sinc, sin(pi x) / (pi x).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace ogpoe::toy {

inline double sinc(double x) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  return std::fabs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
}

struct SincStream {
  static constexpr int kTrain = 500;
  static constexpr int kTest = 1000;
  static constexpr double kNoiseVariance = 0.04;
  std::array<double, kTrain> x{}, y{};
  std::array<double, kTest> x_test{}, y_test{};

  explicit SincStream(unsigned seed) {
    std::mt19937 rng(seed);
    // Uniform on [-4, -0.5) U [0, 4] (total length 7.5).
    std::uniform_real_distribution<double> u(0.0, 7.5);
    for (double& v : x) {
      const double t = u(rng);
      v = t < 3.5 ? -4.0 + t : t - 3.5;
    }
    std::sort(x.begin(), x.end());
    std::normal_distribution<double> noise(0.0, std::sqrt(kNoiseVariance));
    for (int i = 0; i < kTrain; ++i)
      y[static_cast<std::size_t>(i)] = sinc(x[static_cast<std::size_t>(i)]) + noise(rng);
    for (int i = 0; i < kTest; ++i) {
      const double v = -5.0 + 10.0 * static_cast<double>(i) / (kTest - 1);
      x_test[static_cast<std::size_t>(i)] = v;
      y_test[static_cast<std::size_t>(i)] = sinc(v);
    }
  }
};

}  // namespace ogpoe::toy
