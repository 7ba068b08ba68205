// The model's portable serialisation (lib/include/ogpoe/model/wire.hpp, docs/model.md
// "Serialisation"): explicit little-endian fields, no padding, validated enums and flags.
//  - a blob written on x86-64 (tests/lib/fixtures/toy_model_v8.bin) loads on every target and
//    re-serialises to the same bytes: the aarch64 CI stage runs this under qemu-aarch64;
//  - the layout is the documented one (field offsets, little-endian);
//  - invalid content behind a valid CRC (an enum out of range, a flag of 2, a NaN, a count above
//    K) is rejected and leaves the model unchanged.
// Regenerate the fixture (only when the format version changes) with
//   OGPOE_WRITE_GOLDEN=tests/lib/fixtures/toy_model_v8.bin ./ogpoe_lib_test_model_serialization
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

#include "ogpoe/model/crc32.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

using ogpoe::Status;
using ToyModel = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;

constexpr const char* kGolden = OGPOE_SOURCE_DIR "/tests/lib/fixtures/toy_model_v8.bin";
// Where the golden model is queried (x = -0.3 and 0 lie in the toy's gap [-0.5, 0]).
constexpr double kQueries[] = {-4.5, -2.0, -0.3, 0.0, 0.7, 1.9, 3.3, 4.8};

// The golden model: the sinc toy (sorted in x), seed 0, five batches of 20 taken every 100
// samples (so that it covers [-5, 5] with several experts), lambda 0.5 in x / 2.3 units.
void train_golden(ToyModel& model) {
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = 0.5;
  c.input_scale(0) = 2.3;
  c.fit.signal_variance_lower = 0.05;
  c.fusion_nearest = 2;  // not serialised: must survive a load as configured
  ASSERT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(0);
  for (int b = 0; b < 5; ++b)
    ASSERT_EQ(model.add_batch(s.x.data() + 100 * b, s.y.data() + 100 * b, 20), Status::Ok);
}

std::vector<std::uint8_t> serialize(const ToyModel& m) {
  std::vector<std::uint8_t> b(m.serialized_size());
  EXPECT_EQ(m.serialize(b.data(), b.size()), b.size());
  return b;
}

// The golden model, trained once for every test.
const ToyModel& golden_model() {
  static ToyModel model;
  static const bool trained = (train_golden(model), true);
  static_cast<void>(trained);
  return model;
}

std::vector<std::uint8_t> read_file(const char* path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

// Rewrites the CRC trailer so that only the content check can reject the blob.
void reseal(std::vector<std::uint8_t>& b) {
  ogpoe::wire::Writer w{b.data(), b.size() - 4};
  w.u32(ogpoe::crc32(b.data(), w.pos));
}

TEST(ModelSerialization, RoundTripIsByteIdenticalAndPredictsTheSame) {
  const ToyModel& model = golden_model();
  const auto bytes = serialize(model);
  static ToyModel copy;
  copy = ToyModel{};
  copy.set_fusion_nearest(2);  // a prediction setting, not serialised: kept as configured
  ASSERT_EQ(copy.deserialize(bytes.data(), bytes.size()), Status::Ok);
  EXPECT_EQ(serialize(copy), bytes);
  for (double x : kQueries) {
    EXPECT_EQ(copy.predict(&x).mean(0), model.predict(&x).mean(0)) << "x " << x;
    EXPECT_EQ(copy.predict(&x).variance(), model.predict(&x).variance()) << "x " << x;
  }
  EXPECT_EQ(copy.samples(), model.samples());
  EXPECT_EQ(copy.experts(), model.experts());
}

// The documented layout: header of seven u32 and the i32 count, then lambda (f64), rule and
// fusion (u8), all little-endian whatever the host.
TEST(ModelSerialization, LayoutIsExplicitLittleEndian) {
  const ToyModel& model = golden_model();
  const auto b = serialize(model);
  ASSERT_GT(b.size(), 64u);
  EXPECT_EQ(u32_at(b, 0), ToyModel::kMagic);
  EXPECT_EQ(u32_at(b, 4), 8u);  // format version
  EXPECT_EQ(u32_at(b, 8), 1u);  // D
  EXPECT_EQ(u32_at(b, 12), 10u);
  EXPECT_EQ(u32_at(b, 16), 1u);
  EXPECT_EQ(u32_at(b, 20), 32u);
  EXPECT_EQ(u32_at(b, 24), 200u);
  EXPECT_EQ(static_cast<int>(u32_at(b, 28)), model.experts());
  const std::uint64_t bits =
      static_cast<std::uint64_t>(u32_at(b, 32)) | static_cast<std::uint64_t>(u32_at(b, 36)) << 32;
  double lambda = 0.0;
  std::memcpy(&lambda, &bits, sizeof lambda);
  EXPECT_EQ(lambda, 0.5);
  EXPECT_EQ(b[40], 0);  // DpMeansRule::Radius
  EXPECT_EQ(b[41], 0);  // FusionRule::GPoE
  EXPECT_EQ(u32_at(b, b.size() - 4), ogpoe::crc32(b.data(), b.size() - 4));
}

// The fixture was written on x86-64. Every target must load it and write the same bytes back,
// and predict what x86-64 predicted to rounding (the arithmetic may contract differently).
TEST(ModelSerialization, GoldenBlobFromX86LoadsBitIdentically) {
  static ToyModel model;
  if (const char* out = std::getenv("OGPOE_WRITE_GOLDEN")) {
    const auto b = serialize(golden_model());
    std::ofstream(out, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    for (double x : kQueries) std::printf("%.17g, ", golden_model().predict(&x).mean(0));
    std::printf("\n");
  }
  const auto golden = read_file(kGolden);
  ASSERT_FALSE(golden.empty()) << kGolden;
  model = ToyModel{};
  model.set_fusion_nearest(2);
  ASSERT_EQ(model.deserialize(golden.data(), golden.size()), Status::Ok);
  EXPECT_EQ(serialize(model), golden);
  EXPECT_EQ(model.config().fusion_nearest, 2);
  // The golden model's predictions on x86-64 (printed when it was written).
  const double expected[] = {0.038677089374196554,  -0.092220404916649235,  0.36069946503506434,
                             0.18751113336405481,   -0.097895196213142063,  0.030013356465270303,
                             -0.056188343537692746, -6.0888669618185062e-05};
  static_assert(sizeof expected == sizeof kQueries, "one expected value per query");
  for (std::size_t i = 0; i < std::size(kQueries); ++i) {
    const double got = model.predict(&kQueries[i]).mean(0);
    EXPECT_NEAR(got, expected[i], 1e-12 * (1.0 + std::fabs(expected[i]))) << "x " << kQueries[i];
  }
}

// Offsets at D = 1: header 32, lambda 8, rule and fusion 1 + 1, offset and scale 8 + 8, then
// the configured and the effective fit options (8 doubles, 3 flags, a double, 2 i32, 3 doubles).
constexpr std::size_t kFitAt = 32 + 8 + 2 + 16;
constexpr std::size_t kFitBytes = 8 * 8 + 3 + 8 + 2 * 4 + 3 * 8 + 1;  // + optimize_inducing (v5)

TEST(ModelSerialization, InvalidContentBehindAValidCrcIsRejectedAndChangesNothing) {
  const auto good = serialize(golden_model());
  static ToyModel victim;
  victim = ToyModel{};
  ASSERT_EQ(victim.deserialize(good.data(), good.size()), Status::Ok);
  const auto before = good;
  struct Edit {
    const char* what;
    std::size_t at;
    std::uint8_t value;
  } edits[] = {
      {"rule enum out of range", 40, 2},
      {"fusion enum out of range", 41, 6},
      {"expert count above K", 28, 33},
      {"negative expert count", 31, 0x80},
      {"lambda NaN (exponent and mantissa)", 39, 0x7f},
      {"version 3", 4, 3},
      {"flag of 2 (fit.freeze_inducing)", kFitAt + 64, 2},
      {"flag of 2 (lengthscale_bound_from_lambda)", kFitAt + 2 * kFitBytes, 2},
  };
  for (const Edit& e : edits) {
    auto bad = good;
    if (e.at == 39) bad[38] = 0xf8;  // 0x7ff8...: a quiet NaN
    bad[e.at] = e.value;
    reseal(bad);
    EXPECT_EQ(victim.deserialize(bad.data(), bad.size()), Status::CorruptData) << e.what;
    EXPECT_EQ(serialize(victim), before) << e.what << " changed the model";
  }
  // Truncated and extended blobs.
  for (std::size_t cut : {std::size_t{0}, std::size_t{16}, good.size() / 2, good.size() - 1}) {
    std::vector<std::uint8_t> bad(good.begin(), good.begin() + static_cast<long>(cut));
    if (bad.size() >= 4) reseal(bad);
    EXPECT_EQ(victim.deserialize(bad.data(), bad.size()), Status::CorruptData) << "cut " << cut;
  }
  auto longer = good;
  longer.insert(longer.end() - 4, 8, std::uint8_t{0});
  reseal(longer);
  EXPECT_EQ(victim.deserialize(longer.data(), longer.size()), Status::CorruptData);
  EXPECT_EQ(serialize(victim), before);
}

}  // namespace
