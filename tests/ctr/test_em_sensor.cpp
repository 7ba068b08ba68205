// Simulated EM tracker: 0.48 mm RMS (NDI Aurora, cube volume), 40 Hz, deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "ogpoe/ctr/em_sensor.hpp"

namespace {

using namespace ogpoe::ctr;

TEST(CtrEmSensor, ErrorHasTheSpecifiedRmsAndIsUnbiasedAndIsotropic) {
  EmSensor sensor;
  const Vec3 truth(0.01, -0.06, 0.11);
  constexpr int kN = 40000;
  double sq = 0.0;
  Vec3 mean = Vec3::Zero(), axis_sq = Vec3::Zero();
  for (int k = 0; k < kN; ++k) {
    const Vec3 e = sensor.measure(static_cast<std::uint64_t>(k) * 25000u, truth).position_m - truth;
    sq += e.squaredNorm();
    mean += e;
    axis_sq += e.cwiseAbs2();
  }
  const double rms = std::sqrt(sq / kN);
  EXPECT_NEAR(rms, 0.48e-3, 0.01 * 0.48e-3);  // 1 % (the estimate's s.d. is ~0.4 %)
  EXPECT_LT((mean / kN).norm(), 1e-5);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(std::sqrt(axis_sq[i] / kN), 0.48e-3 / std::sqrt(3.0), 1e-5);
}

TEST(CtrEmSensor, ReportsAt40HzOnItsOwnClock) {
  EmSensor sensor;
  EXPECT_EQ(sensor.period_us(), 25000u);
  int frames = 0;
  for (std::uint64_t t = 1000; t < 1000 + 2'000'000; t += 1000)  // 2 s polled at 1 kHz
    if (sensor.due(t)) ++frames;
  EXPECT_EQ(frames, 80);
  EmSensor late;
  int late_frames = 0;
  for (std::uint64_t t = 0; t < 1'000'000; t += 7000)  // irregular polling does not add frames
    if (late.due(t)) ++late_frames;
  EXPECT_LE(late_frames, 40);
  EXPECT_GE(late_frames, 39);
}

TEST(CtrEmSensor, DeterministicForASeedAndFramesCount) {
  EmSensor a, b;
  EmSensorParams other;
  other.seed = 99;
  EmSensor c(other);
  const Vec3 p(0.0, 0.0, 0.1);
  bool differs = false;
  for (std::uint32_t k = 0; k < 100; ++k) {
    const EmMeasurement ma = a.measure(k, p), mb = b.measure(k, p), mc = c.measure(k, p);
    EXPECT_EQ(ma.position_m, mb.position_m);
    EXPECT_EQ(ma.frame, k);
    EXPECT_EQ(ma.timestamp_us, k);
    differs = differs || (ma.position_m != mc.position_m);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
