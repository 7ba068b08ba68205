// Counts heap calls (malloc family and operator new) made by the current thread while armed.
// Interposes the allocator symbols; unavailable under ASan/TSan, which own those symbols.
#pragma once

#include <cstdint>

namespace ogpoe::test {

/// True when this build counts allocations (false under sanitizers).
bool alloc_counting_available() noexcept;

/// RAII scope: counts the heap calls made by the constructing thread until destruction.
class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  /// Heap calls (malloc, calloc, realloc, aligned allocations, operator new) so far in the scope.
  std::uint64_t count() const noexcept;

 private:
  std::uint64_t start_;
};

/// Total heap calls the current thread made while any scope was armed on it.
std::uint64_t thread_alloc_count() noexcept;

}  // namespace ogpoe::test

/// Skips the current GoogleTest when allocation counting is not available, saying why.
#define OGPOE_REQUIRE_ALLOC_COUNTING()                                                 \
  do {                                                                                 \
    if (!::ogpoe::test::alloc_counting_available())                                    \
      GTEST_SKIP() << "allocation counting is unavailable under sanitizers (they own " \
                      "malloc); the release build runs this test";                     \
  } while (0)
