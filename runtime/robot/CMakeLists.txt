# ogpoe-robot: the deployable executable for the CTR rig (docs/deploy.md). It joins the runtime,
# the HAL (SocketCAN, termios), the CTR learner and the trajectory application of
# sim/experiments, so it is configured after sim/ (top-level CMakeLists.txt).
#
# Linked statically by default: one self-contained file to copy onto the robot PC, and the very
# binary the HIL test boots in the PREEMPT_RT guest (a busybox initramfs without a C++ runtime).
option(OGPOE_ROBOT_STATIC "Link ogpoe-robot statically" ON)

add_library(ogpoe_robot_config STATIC robot_config.cpp)
target_include_directories(ogpoe_robot_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The parser needs the CTR's home and the HAL's drive table only (it is fuzzed alone).
target_link_libraries(ogpoe_robot_config PUBLIC ogpoe::ctr ogpoe::runtime ogpoe::hal)
ogpoe_apply_warnings(ogpoe_robot_config)

add_executable(ogpoe-robot robot_main.cpp)
target_link_libraries(ogpoe-robot PRIVATE ogpoe_robot_config ogpoe_ctr_experiments)
ogpoe_apply_warnings(ogpoe-robot)
if(OGPOE_ROBOT_STATIC AND NOT OGPOE_SANITIZE)
  target_link_options(ogpoe-robot PRIVATE -static)
endif()

include(GNUInstallDirs)
# The unit names the installed binary and the configuration's path.
set(OGPOE_ROBOT_BIN ${CMAKE_INSTALL_FULL_BINDIR}/ogpoe-robot)
set(OGPOE_ROBOT_CONF ${CMAKE_INSTALL_FULL_SYSCONFDIR}/ogpoe/robot.conf)
set(OGPOE_ROBOT_DOC ${CMAKE_INSTALL_FULL_DOCDIR}/deploy.md)
configure_file(ogpoe-robot.service.in ${CMAKE_CURRENT_BINARY_DIR}/ogpoe-robot.service @ONLY)
install(TARGETS ogpoe-robot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT robot)
install(TARGETS ogpoe_opview ogpoe_telemetry_decode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT robot)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ogpoe-robot.service
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/systemd/system COMPONENT robot)
# The example is installed next to where the unit expects the real one; the operator copies it
# to robot.conf and edits it (docs/deploy.md): an install never overwrites a rig's settings.
install(FILES robot.conf DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/ogpoe RENAME robot.conf.example
        COMPONENT robot)
install(FILES robot.conf DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT robot)
install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT robot)
