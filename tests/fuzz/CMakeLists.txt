# Fuzzing: libFuzzer targets (clang only, OGPOE_BUILD_FUZZERS=ON; scripts/fuzz.sh builds and
# runs them) and, in every build, the corpus replay gtest that runs each target's source as
# plain code over tests/fuzz/corpus/<target>/ (seeds + crash/regression inputs).
option(OGPOE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(OGPOE_FUZZ_TARGETS ndi_parser canopen)

add_library(ogpoe_fuzz_targets STATIC fuzz_ndi_parser.cpp fuzz_canopen.cpp)
target_link_libraries(ogpoe_fuzz_targets PUBLIC ogpoe::hal ogpoe::sim_devices)
ogpoe_apply_warnings(ogpoe_fuzz_targets)
ogpoe_add_gtest(ogpoe_fuzz_test_corpus_replay SOURCES test_corpus_replay.cpp
  LIBS ogpoe_fuzz_targets LABELS "hal;fuzz" TIMEOUT 120)

if(OGPOE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OGPOE_BUILD_FUZZERS needs clang (scripts/fuzz.sh sets it)")
  endif()
  foreach(t IN LISTS OGPOE_FUZZ_TARGETS)
    add_executable(ogpoe_fuzz_${t} fuzz_${t}.cpp)
    target_compile_definitions(ogpoe_fuzz_${t} PRIVATE OGPOE_LIBFUZZER)
    target_compile_options(ogpoe_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr -g)
    target_link_options(ogpoe_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr)
    target_link_libraries(ogpoe_fuzz_${t} PRIVATE ogpoe::hal ogpoe::sim_devices)
  endforeach()
endif()
