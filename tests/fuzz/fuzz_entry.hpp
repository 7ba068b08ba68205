// One source, two builds: with OGPOE_LIBFUZZER (clang -fsanitize=fuzzer, scripts/fuzz.sh) the
// target is libFuzzer's entry point; otherwise it is a plain function the corpus-replay gtest
// calls on every file under tests/fuzz/corpus/<target>/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

/// Property violated: abort loudly (libFuzzer records the input as a crash).
#define OGPOE_FUZZ_CHECK(cond)                                                                 \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::fprintf(stderr, "fuzz property violated: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                            \
    }                                                                                          \
  } while (0)

#ifdef OGPOE_LIBFUZZER
#define OGPOE_FUZZ_TARGET(name)                                                       \
  static int name##_body(const std::uint8_t* data, std::size_t size) noexcept;        \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return name##_body(data, size);                                                   \
  }                                                                                   \
  static int name##_body(const std::uint8_t* data, std::size_t size) noexcept
#else
#define OGPOE_FUZZ_TARGET(name) int name(const std::uint8_t* data, std::size_t size) noexcept
#endif
