// Single-producer single-consumer ring with drop-oldest overflow. The producer is the RT loop and
// must never wait, so when the ring is full it overwrites the oldest element; the consumer detects
// each overwritten element and counts it in dropped().
//
// Each slot is a small seqlock (Boehm, "Can seqlocks get along with programming language memory
// models?", MSPC 2012): the producer marks the slot odd, stores the payload, marks it even with
// the lap number; the consumer accepts a slot only if it saw the expected even sequence before and
// after copying. The payload is stored as atomic words (release stores, acquire loads: the
// fence-free seqlock variant of that paper), so a copy racing with an overwrite is well defined
// (and ThreadSanitizer-clean) and is simply discarded.
//
// Costs: push O(sizeof(T)), wait-free, allocates never, no syscalls. pop O(sizeof(T)), lock-free.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace ogpoe::runtime {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring elements are copied as raw words");
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "capacity must be a power of two");
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / 8;

 public:
  static constexpr std::size_t capacity() noexcept { return Capacity; }

  /// Producer only. Never fails: a full ring loses its oldest element.
  void push(const T& value) noexcept {
    const std::uint64_t i = head_.load(std::memory_order_relaxed);
    Slot& s = slots_[i & (Capacity - 1)];
    std::uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    s.seq.store(2 * i + 1, std::memory_order_relaxed);
    // Release on each word keeps the odd mark ahead of every payload word (no standalone fence:
    // GCC's ThreadSanitizer does not support atomic_thread_fence). Plain moves on x86.
    for (std::size_t w = 0; w < kWords; ++w) s.words[w].store(words[w], std::memory_order_release);
    s.seq.store(2 * i + 2, std::memory_order_release);
    head_.store(i + 1, std::memory_order_release);
    pushed_.store(i + 1, std::memory_order_relaxed);
  }

  /// Consumer only. Returns false when nothing is available.
  bool pop(T& out) noexcept {
    for (;;) {
      const std::uint64_t head = head_.load(std::memory_order_acquire);
      if (tail_ == head) return false;
      if (head - tail_ > Capacity) {  // the producer lapped us: those elements are gone
        add_dropped(head - tail_ - Capacity);
        tail_ = head - Capacity;
      }
      Slot& s = slots_[tail_ & (Capacity - 1)];
      const std::uint64_t expected = 2 * tail_ + 2;
      const std::uint64_t s1 = s.seq.load(std::memory_order_acquire);
      if (s1 != expected) {  // being overwritten (odd) or already overwritten by a later lap
        add_dropped(1);
        ++tail_;
        continue;
      }
      std::uint64_t words[kWords];
      // Acquire on each word: if any word came from a later overwrite, the re-read of seq below
      // is ordered after it and sees that overwrite's odd mark.
      for (std::size_t w = 0; w < kWords; ++w)
        words[w] = s.words[w].load(std::memory_order_acquire);
      const std::uint64_t s2 = s.seq.load(std::memory_order_relaxed);
      ++tail_;
      if (s2 != s1) {  // overwritten while we copied
        add_dropped(1);
        continue;
      }
      std::memcpy(&out, words, sizeof(T));
      popped_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
  }

  /// Elements lost to overflow (consumer's count; any thread may read it).
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t pushed() const noexcept { return pushed_.load(std::memory_order_relaxed); }
  std::uint64_t popped() const noexcept { return popped_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    std::atomic<std::uint64_t> seq{0};
    std::atomic<std::uint64_t> words[kWords];
  };
  void add_dropped(std::uint64_t n) noexcept {
    dropped_.store(dropped_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }

  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::uint64_t tail_ = 0;  // consumer-private
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> popped_{0};
  alignas(64) std::atomic<std::uint64_t> pushed_{0};
  alignas(64) Slot slots_[Capacity] = {};
};

}  // namespace ogpoe::runtime
