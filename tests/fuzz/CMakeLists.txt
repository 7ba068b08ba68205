# Fuzzing: libFuzzer targets (clang only, OGPOE_BUILD_FUZZERS=ON; scripts/fuzz.sh builds and
# runs them) and, in every build, the corpus replay gtest that runs each target's source as
# plain code over tests/fuzz/corpus/<target>/ (seeds + crash/regression inputs).
option(OGPOE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# Every parser of the project: the NDI protocol, CANopen, the CAN error-frame decoder, the
# checkpoint loader (with the learners' deserialisation), the configuration file, the telemetry
# decoder and ogpoe-stream's CSV reader.
# And ogpoe-robot's configuration (robot_config), when runtime/robot is in the build.
set(OGPOE_FUZZ_TARGETS ndi_parser canopen can_error checkpoint config telemetry stream_csv)
set(OGPOE_FUZZ_LIBS ogpoe::hal ogpoe::sim_devices ogpoe::runtime ogpoe::lib ogpoe::shapes
    ogpoe_stream_core)
if(TARGET ogpoe_robot_config)
  list(APPEND OGPOE_FUZZ_TARGETS robot_config)
  list(APPEND OGPOE_FUZZ_LIBS ogpoe_robot_config)
endif()

set(_fuzz_sources "")
foreach(t IN LISTS OGPOE_FUZZ_TARGETS)
  list(APPEND _fuzz_sources fuzz_${t}.cpp)
endforeach()
add_library(ogpoe_fuzz_targets STATIC ${_fuzz_sources})
target_link_libraries(ogpoe_fuzz_targets PUBLIC ${OGPOE_FUZZ_LIBS})
ogpoe_apply_warnings(ogpoe_fuzz_targets)
ogpoe_add_gtest(ogpoe_fuzz_test_corpus_replay SOURCES test_corpus_replay.cpp
  LIBS ogpoe_fuzz_targets LABELS "hal;fuzz" TIMEOUT 120)
if(TARGET ogpoe_robot_config)
  target_compile_definitions(ogpoe_fuzz_test_corpus_replay PRIVATE OGPOE_FUZZ_ROBOT_CONFIG)
endif()

if(OGPOE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OGPOE_BUILD_FUZZERS needs clang (scripts/fuzz.sh sets it)")
  endif()
  foreach(t IN LISTS OGPOE_FUZZ_TARGETS)
    add_executable(ogpoe_fuzz_${t} fuzz_${t}.cpp)
    target_compile_definitions(ogpoe_fuzz_${t} PRIVATE OGPOE_LIBFUZZER)
    target_compile_options(ogpoe_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr -g)
    target_link_options(ogpoe_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr)
    target_link_libraries(ogpoe_fuzz_${t} PRIVATE ${OGPOE_FUZZ_LIBS})
  endforeach()
endif()
