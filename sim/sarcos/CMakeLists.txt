# ogpoe-sarcos: the SARCOS inverse-dynamics benchmark (issue 6, docs/results/sarcos.md).
find_package(ZLIB REQUIRED)

# The M sweep (Fig. 3) needs one model shape per M; lib/ precompiles them (OGPOE_LIB_SHAPES), so
# each shape file here only instantiates the benchmark's runner.
option(OGPOE_SARCOS_SWEEP_SHAPES "ogpoe-sarcos: build M = 20..70 for the Fig. 3 M sweep"
       ${OGPOE_M_SWEEP_SHAPES})
set(sarcos_shapes shape_m50_r1.cpp shape_m50_r7.cpp)
if(OGPOE_SARCOS_SWEEP_SHAPES)
  list(APPEND sarcos_shapes shape_m20_r1.cpp shape_m30_r1.cpp shape_m40_r1.cpp shape_m60_r1.cpp
       shape_m70_r1.cpp)
endif()

# Data loading, the exact GP baseline and the stream runner at every built shape; shared with
# tests/sarcos.
add_library(ogpoe_sarcos_core STATIC sarcos_data.cpp exact_gp.cpp ${sarcos_shapes})
target_include_directories(ogpoe_sarcos_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogpoe_sarcos_core PUBLIC ogpoe::lib ogpoe::shapes ZLIB::ZLIB)
if(NOT OGPOE_SARCOS_SWEEP_SHAPES)
  target_compile_definitions(ogpoe_sarcos_core PUBLIC OGPOE_SARCOS_NO_SWEEP_SHAPES)
endif()
ogpoe_apply_warnings(ogpoe_sarcos_core)

add_executable(ogpoe-sarcos sarcos_main.cpp)
target_link_libraries(ogpoe-sarcos PRIVATE ogpoe_sarcos_core)
ogpoe_apply_warnings(ogpoe-sarcos)
