# Host tests of hal/ and sim/devices: codecs, the CiA 402 master against simulated drives over
# the in-process bus, the NDI tracker client against the simulated tracker, the Linux termios
# port over a real pty, robustness (malformed frames, CRC errors, garbage, timeouts, faults,
# bus-off) and the fuzz regression corpus (tests/fuzz/corpus) replayed through the fuzz targets.
ogpoe_add_gtest_dir(hal LIBS ogpoe::hal ogpoe::sim_devices)
# The full simulated loop needs sim/ctr's robot (built when present).
if(TARGET ogpoe::sim_devices_ctr)
  ogpoe_add_gtest(ogpoe_hal_test_ctr_closed_loop SOURCES ctr_closed_loop.cpp
    LIBS ogpoe::hal ogpoe::sim_devices_ctr LABELS hal TIMEOUT 120)
endif()

# Benchmark (not in ctest): cost of a master cycle and of parsing one BX reply.
if(OGPOE_BUILD_BENCHMARKS AND NOT CMAKE_CROSSCOMPILING AND TARGET benchmark::benchmark_main)
  add_executable(ogpoe_bench_hal bench_hal.cpp)
  target_link_libraries(ogpoe_bench_hal PRIVATE ogpoe::hal ogpoe::sim_devices ogpoe_test_support
                                                benchmark::benchmark_main)
  ogpoe_apply_warnings(ogpoe_bench_hal)
endif()
