# ogpoe-sarcos: the SARCOS inverse-dynamics benchmark (issue 6, docs/results/sarcos.md).
find_package(ZLIB REQUIRED)

# Data loading, the exact GP baseline and the stream runner; shared with tests/sarcos.
add_library(ogpoe_sarcos_core STATIC sarcos_data.cpp exact_gp.cpp)
target_include_directories(ogpoe_sarcos_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogpoe_sarcos_core PUBLIC ogpoe::lib ZLIB::ZLIB)
ogpoe_apply_warnings(ogpoe_sarcos_core)

add_executable(ogpoe-sarcos sarcos_main.cpp shape_m20_r1.cpp shape_m30_r1.cpp shape_m40_r1.cpp
               shape_m50_r1.cpp shape_m60_r1.cpp shape_m70_r1.cpp shape_m50_r7.cpp)
target_link_libraries(ogpoe-sarcos PRIVATE ogpoe_sarcos_core)
ogpoe_apply_warnings(ogpoe-sarcos)
