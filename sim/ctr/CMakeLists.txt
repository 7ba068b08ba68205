# ogpoe::ctr — the simulated three-tube concentric-tube robot: Cosserat-rod model solved by
# shooting, the "true" robot (unmodelled effects, contact), the EM tracker and the trajectories.
file(GLOB OGPOE_CTR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ogpoe_ctr STATIC ${OGPOE_CTR_SOURCES})
add_library(ogpoe::ctr ALIAS ogpoe_ctr)
target_include_directories(ogpoe_ctr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ogpoe_ctr PUBLIC ogpoe::lib)
ogpoe_apply_warnings(ogpoe_ctr STRICT)
# The solver runs inside the RT loop: keep it free of exceptions and RTTI like lib/.
target_compile_options(ogpoe_ctr PRIVATE -fno-exceptions -fno-rtti)

add_executable(ogpoe_ctr_report tools/ctr_report.cpp)
target_link_libraries(ogpoe_ctr_report PRIVATE ogpoe::ctr)
ogpoe_apply_warnings(ogpoe_ctr_report)

# tests/bench/CMakeLists.txt links benchmarks with ogpoe::lib only; bench_ctr.cpp needs this
# library. The bench target is created later (tests/ is added after sim/), so link it once the
# top-level directory has been processed.
function(ogpoe_ctr_link_bench)
  if(TARGET ogpoe_bench_ctr)
    target_link_libraries(ogpoe_bench_ctr PRIVATE ogpoe::ctr)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL ogpoe_ctr_link_bench)
