// Always-on timing counters for the RT loop (after PX4's perf_counter): count, min, max, last, sum
// and a histogram per stage. One writer (the RT thread) updates them with relaxed loads and
// stores (no read-modify-write, no lock prefix); any thread may read them. A reader may see the
// fields of one stage from slightly different cycles, which is fine for monitoring.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ogpoe::runtime {

/// Histogram of durations [ns] with 1 us bins below 1024 us, 64 us bins up to 66.5 ms, and an
/// overflow bin. ~8 KB; recording is O(1).
class DurationHistogram {
 public:
  static constexpr std::size_t kFineBins = 1024;    // [0, 1024) us, 1 us wide
  static constexpr std::size_t kCoarseBins = 1024;  // [1024, 66560) us, 64 us wide
  static constexpr std::size_t kBins = kFineBins + kCoarseBins + 1;
  static constexpr std::int64_t kCoarseWidthUs = 64;

  static constexpr std::size_t bin_of(std::int64_t ns) noexcept {
    const std::int64_t us = ns < 0 ? 0 : ns / 1000;
    if (us < static_cast<std::int64_t>(kFineBins)) return static_cast<std::size_t>(us);
    const std::int64_t c = (us - static_cast<std::int64_t>(kFineBins)) / kCoarseWidthUs;
    if (c < static_cast<std::int64_t>(kCoarseBins)) return kFineBins + static_cast<std::size_t>(c);
    return kBins - 1;
  }
  /// Lower edge of a bin [us].
  static constexpr std::int64_t bin_lower_us(std::size_t b) noexcept {
    if (b < kFineBins) return static_cast<std::int64_t>(b);
    return static_cast<std::int64_t>(kFineBins) +
           static_cast<std::int64_t>(b - kFineBins) * kCoarseWidthUs;
  }

  /// Single writer.
  void record(std::int64_t ns) noexcept {
    std::atomic<std::uint32_t>& c = bins_[bin_of(ns)];
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  std::uint32_t bin(std::size_t b) const noexcept {
    return bins_[b].load(std::memory_order_relaxed);
  }
  std::uint64_t total() const noexcept {
    std::uint64_t n = 0;
    for (const auto& b : bins_) n += b.load(std::memory_order_relaxed);
    return n;
  }
  /// The bin lower edge [us] below which a fraction q of the samples lie (q in [0,1]).
  std::int64_t quantile_us(double q) const noexcept {
    const std::uint64_t n = total();
    if (n == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(n - 1));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += bins_[b].load(std::memory_order_relaxed);
      if (seen > rank) return bin_lower_us(b);
    }
    return bin_lower_us(kBins - 1);
  }
  void reset() noexcept {
    for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  }

 private:
  std::array<std::atomic<std::uint32_t>, kBins> bins_{};
};

/// Count / min / max / last / sum of one stage's durations, plus its histogram.
class StageCounter {
 public:
  void record(std::int64_t ns) noexcept {
    const std::uint64_t n = count_.load(std::memory_order_relaxed);
    if (n == 0 || ns < min_.load(std::memory_order_relaxed))
      min_.store(ns, std::memory_order_relaxed);
    if (n == 0 || ns > max_.load(std::memory_order_relaxed))
      max_.store(ns, std::memory_order_relaxed);
    last_.store(ns, std::memory_order_relaxed);
    sum_.store(sum_.load(std::memory_order_relaxed) + ns, std::memory_order_relaxed);
    hist_.record(ns);
    count_.store(n + 1, std::memory_order_relaxed);
  }
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  std::int64_t min_ns() const noexcept { return min_.load(std::memory_order_relaxed); }
  std::int64_t max_ns() const noexcept { return max_.load(std::memory_order_relaxed); }
  std::int64_t last_ns() const noexcept { return last_.load(std::memory_order_relaxed); }
  std::int64_t sum_ns() const noexcept { return sum_.load(std::memory_order_relaxed); }
  double mean_ns() const noexcept {
    const std::uint64_t n = count();
    return n == 0 ? 0.0 : static_cast<double>(sum_ns()) / static_cast<double>(n);
  }
  const DurationHistogram& histogram() const noexcept { return hist_; }

 private:
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> min_{0};
  std::atomic<std::int64_t> max_{0};
  std::atomic<std::int64_t> last_{0};
  std::atomic<std::int64_t> sum_{0};
  DurationHistogram hist_;
};

/// The RT loop's stages. WakeLatency = actual wake-up - planned deadline.
enum class Stage : std::uint8_t { WakeLatency, Read, Step, Safety, Write, Cycle, Count };

constexpr const char* to_string(Stage s) noexcept {
  switch (s) {
    case Stage::WakeLatency:
      return "wake_latency";
    case Stage::Read:
      return "read";
    case Stage::Step:
      return "step";
    case Stage::Safety:
      return "safety";
    case Stage::Write:
      return "write";
    case Stage::Cycle:
      return "cycle";
    case Stage::Count:
      break;
  }
  return "?";
}

inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::Count);

struct LoopTiming {
  std::array<StageCounter, kStageCount> stages;
  StageCounter& operator[](Stage s) noexcept { return stages[static_cast<std::size_t>(s)]; }
  const StageCounter& operator[](Stage s) const noexcept {
    return stages[static_cast<std::size_t>(s)];
  }
};

}  // namespace ogpoe::runtime
