# ogpoe-robot (runtime/robot): its configuration and its command line (label `robot`). The robot
# itself, on vcan and a pty against simulated drives and tracker, is the HIL test (tests/hil).
if(NOT TARGET ogpoe-robot)
  return()
endif()
ogpoe_add_gtest(ogpoe_robot_test_robot_config SOURCES test_robot_config.cpp
                LIBS ogpoe_robot_config LABELS robot)
ogpoe_add_gtest(ogpoe_robot_test_robot_cli SOURCES test_robot_cli.cpp LABELS robot)
target_compile_definitions(ogpoe_robot_test_robot_cli PRIVATE
  OGPOE_ROBOT_BIN="$<TARGET_FILE:ogpoe-robot>"
  OGPOE_ROBOT_EXAMPLE="${PROJECT_SOURCE_DIR}/runtime/robot/robot.conf")
add_dependencies(ogpoe_robot_test_robot_cli ogpoe-robot)

# The install rules (cmake --install --component robot) and the installed binary.
add_test(NAME robot_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install-check)
set_tests_properties(robot_install PROPERTIES LABELS robot TIMEOUT 120)
