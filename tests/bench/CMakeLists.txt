# Google Benchmark programs: every bench_*.cpp becomes ogpoe_bench_<name>. Run them by hand or with
# scripts/bench.sh; they are not part of ctest (timings are not pass/fail on a noisy machine).
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS benches)
  get_filename_component(stem ${src} NAME_WE)
  string(REPLACE "bench_" "" short ${stem})
  add_executable(ogpoe_bench_${short} ${src})
  target_link_libraries(ogpoe_bench_${short} PRIVATE ogpoe::lib ogpoe::shapes ogpoe_test_support benchmark::benchmark_main)
  ogpoe_apply_warnings(ogpoe_bench_${short})
endforeach()
