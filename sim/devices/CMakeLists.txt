# ogpoe::sim_devices — simulated CiA 402 drives and the NDI-like EM tracker, speaking the real
# protocols over any ogpoe::hal interface (in-process sim HAL on the host, vcan/pty in HIL).
file(GLOB OGPOE_SIM_DEVICES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ogpoe_sim_devices STATIC ${OGPOE_SIM_DEVICES_SOURCES})
add_library(ogpoe::sim_devices ALIAS ogpoe_sim_devices)
target_include_directories(ogpoe_sim_devices PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ogpoe_sim_devices PUBLIC ogpoe::hal)
ogpoe_apply_warnings(ogpoe_sim_devices STRICT)

# The drives -> CTR robot -> EM tracker adapter, when the CTR simulation is in the tree.
if(TARGET ogpoe::ctr)
  add_library(ogpoe_sim_devices_ctr STATIC ctr/ctr_tip_source.cpp)
  add_library(ogpoe::sim_devices_ctr ALIAS ogpoe_sim_devices_ctr)
  target_link_libraries(ogpoe_sim_devices_ctr PUBLIC ogpoe::sim_devices ogpoe::ctr)
  ogpoe_apply_warnings(ogpoe_sim_devices_ctr)
endif()
