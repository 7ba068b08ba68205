# Runtime tests (label `runtime`): one GoogleTest program per test_*.cpp. The HAL integration
# test also needs the simulated devices of sim/devices.
set(OGPOE_RUNTIME_TEST_LIBS ogpoe::runtime)
if(TARGET ogpoe::sim_devices)
  list(APPEND OGPOE_RUNTIME_TEST_LIBS ogpoe::sim_devices)
endif()
# The deferred reservoir fit on a thread (test_reservoir_fit_thread.cpp) uses the toy's shape.
list(APPEND OGPOE_RUNTIME_TEST_LIBS ogpoe::shapes)
ogpoe_add_gtest_dir(runtime LIBS ${OGPOE_RUNTIME_TEST_LIBS})
