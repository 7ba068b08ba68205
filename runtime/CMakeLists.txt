# ogpoe::runtime — the firmware-like runtime: RT loop, training worker, lock-free hand-off,
# state machine, safety, telemetry, checkpoints, configuration, operator link (docs/runtime.md).
file(GLOB OGPOE_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ogpoe_runtime STATIC ${OGPOE_RUNTIME_SOURCES})
add_library(ogpoe::runtime ALIAS ogpoe_runtime)
target_include_directories(ogpoe_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ogpoe_runtime PUBLIC ogpoe::lib Threads::Threads)
# The HAL adapters (hal_clock.hpp) need hal/; the rest of the runtime does not.
if(TARGET ogpoe::hal)
  target_link_libraries(ogpoe_runtime PUBLIC ogpoe::hal)
endif()
target_compile_features(ogpoe_runtime PUBLIC cxx_std_17)
ogpoe_apply_warnings(ogpoe_runtime STRICT)

# Operator view and telemetry decoder.
add_executable(ogpoe_opview tools/opview.cpp)
target_link_libraries(ogpoe_opview PRIVATE ogpoe::runtime)
ogpoe_apply_warnings(ogpoe_opview STRICT)

add_executable(ogpoe_telemetry_decode tools/telemetry_decode.cpp)
target_link_libraries(ogpoe_telemetry_decode PRIVATE ogpoe::runtime)
ogpoe_apply_warnings(ogpoe_telemetry_decode STRICT)

# Wake-up latency benchmark next to cyclictest (not part of ctest: timings are not pass/fail).
add_executable(ogpoe_runtime_latency bench/latency_bench.cpp)
target_link_libraries(ogpoe_runtime_latency PRIVATE ogpoe::runtime)
ogpoe_apply_warnings(ogpoe_runtime_latency STRICT)

# Demo: the runtime on the loopback plant, configured from a file (runtime/tools/demo.conf).
add_executable(ogpoe_runtime_demo tools/demo.cpp)
target_link_libraries(ogpoe_runtime_demo PRIVATE ogpoe::runtime)
ogpoe_apply_warnings(ogpoe_runtime_demo STRICT)
