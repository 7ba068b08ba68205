// Lock-free hand-off of model snapshots from the training worker to the RT loop: a triple buffer.
//
// Why a triple buffer and not a seqlock double buffer: a snapshot is tens to hundreds of KB. With a
// seqlock the RT loop would either copy the whole snapshot out (hundreds of KB per read, on the RT
// path) or predict in place and retry when the sequence changed, which makes its cost unbounded
// (a writer publishing fast can starve it) and is a data race on non-atomic memory. With three
// buffers the writer always owns one ("back"), the reader one ("front"), and the third ("middle")
// is exchanged with a single atomic exchange by either side. Neither side ever waits or retries,
// the reader never copies, and the writer copies exactly once per publish (export_snapshot into
// its back buffer). Cost: 3x the snapshot memory, allocated once at start-up.
//
// Threads: exactly one writer (the worker) and one reader (the RT loop).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <new>

namespace ogpoe::runtime {

template <typename S>
class SnapshotBuffer {
 public:
  /// Init-only: allocates and zero-initialises (pre-faults) the three buffers.
  SnapshotBuffer() : buffers_(new S[3]()) {}
  SnapshotBuffer(const SnapshotBuffer&) = delete;
  SnapshotBuffer& operator=(const SnapshotBuffer&) = delete;

  // ---- writer (worker thread) ----
  /// The buffer the writer fills next. Valid until publish().
  S& back() noexcept { return buffers_[back_]; }
  /// Makes back() the newest snapshot. Wait-free, never fails.
  void publish() noexcept {
    const std::uint32_t old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    if ((old & kFresh) != 0) superseded_.fetch_add(1, std::memory_order_relaxed);
    back_ = old & kIndexMask;
    published_.fetch_add(1, std::memory_order_relaxed);
  }

  // ---- reader (RT thread) ----
  /// The newest complete snapshot, or nullptr before the first publish. Wait-free; the pointer
  /// stays valid and unchanged until the reader's next acquire().
  const S* acquire() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndexMask;
      have_front_ = true;
      acquired_.fetch_add(1, std::memory_order_relaxed);
    }
    return have_front_ ? &buffers_[front_] : nullptr;
  }
  /// The reader's current snapshot without looking for a newer one.
  const S* current() const noexcept { return have_front_ ? &buffers_[front_] : nullptr; }

  // ---- counters (any thread) ----
  std::uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }
  std::uint64_t acquired() const noexcept { return acquired_.load(std::memory_order_relaxed); }
  /// Publishes replaced by a newer one before the reader took them (not lost: the reader always
  /// gets the newest; this only says the writer outpaced the reader).
  std::uint64_t superseded() const noexcept { return superseded_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kIndexMask = 3;
  static constexpr std::uint32_t kFresh = 4;
  std::unique_ptr<S[]> buffers_;
  alignas(64) std::atomic<std::uint32_t> middle_{1};
  alignas(64) std::uint32_t back_ = 0;  // writer-private
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> superseded_{0};
  alignas(64) std::uint32_t front_ = 2;  // reader-private
  bool have_front_ = false;
  std::atomic<std::uint64_t> acquired_{0};
};

}  // namespace ogpoe::runtime
