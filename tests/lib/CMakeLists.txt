# The tests' one trainer shape that lib/ does not ship, compiled once
# (support/toy_exact_capacity.hpp).
add_library(ogpoe_test_shapes STATIC ../support/toy_exact_capacity.cpp)
target_include_directories(ogpoe_test_shapes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(ogpoe_test_shapes PUBLIC ogpoe::lib ogpoe::shapes)
target_compile_definitions(ogpoe_test_shapes PRIVATE EIGEN_RUNTIME_NO_MALLOC)
ogpoe_apply_warnings(ogpoe_test_shapes)

# Dense references compiled once, apart from the tests that use them (their eigen solvers are
# most of such a test's compile).
add_library(ogpoe_test_reference STATIC ../support/online_evidence_reference.cpp)
target_include_directories(ogpoe_test_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(ogpoe_test_reference PUBLIC ogpoe::lib)  # Eigen
target_compile_definitions(ogpoe_test_reference PRIVATE EIGEN_RUNTIME_NO_MALLOC)
ogpoe_apply_warnings(ogpoe_test_reference)

ogpoe_add_gtest_dir(lib LIBS ogpoe_toy ogpoe_test_shapes ogpoe_test_reference)
# Toy regression bound: measured median of seeds 0-9 is 0.0399 (docs/results/toy.md), plus margin.
target_compile_definitions(ogpoe_lib_test_ogpoe_model PRIVATE OGPOE_TOY_RMSE_BOUND=0.050)

# The no-heap symbol check must pass on lib/ and must reject an archive that uses the heap, including
# through a dynamic-size Eigen product. Given objdump and Python it allows Eigen's level-3 drivers.
find_package(Python3 COMPONENTS Interpreter)
add_library(ogpoe_fixture_uses_heap STATIC fixtures/uses_heap.cpp)
add_library(ogpoe_fixture_uses_dynamic_eigen STATIC fixtures/uses_dynamic_eigen.cpp)
target_link_libraries(ogpoe_fixture_uses_dynamic_eigen PRIVATE ogpoe::lib)
target_compile_options(ogpoe_fixture_uses_dynamic_eigen PRIVATE -fno-exceptions)
add_test(NAME lib_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_lib_objects>
          -DOBJDUMP=${CMAKE_OBJDUMP} -DPYTHON=${Python3_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
add_test(NAME lib_no_heap_check_rejects_heap_user
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_fixture_uses_heap>
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
add_test(NAME lib_no_heap_check_rejects_dynamic_eigen
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_fixture_uses_dynamic_eigen>
          -DOBJDUMP=${CMAKE_OBJDUMP} -DPYTHON=${Python3_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
add_test(NAME lib_dense_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_dense>
          -DOBJDUMP=${CMAKE_OBJDUMP} -DPYTHON=${Python3_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
add_test(NAME lib_lbfgsb_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_lbfgsb>
          -DOBJDUMP=${CMAKE_OBJDUMP} -DPYTHON=${Python3_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
set_tests_properties(lib_no_heap_symbols lib_dense_no_heap_symbols lib_lbfgsb_no_heap_symbols
  lib_no_heap_check_rejects_heap_user
  lib_no_heap_check_rejects_dynamic_eigen PROPERTIES LABELS lib)
set_tests_properties(lib_no_heap_check_rejects_heap_user lib_no_heap_check_rejects_dynamic_eigen PROPERTIES
  PASS_REGULAR_EXPRESSION "lib/ must not use the heap or exceptions.*(malloc|operator new)")
# Unoptimised code keeps Eigen's dead allocation branches (lib/CMakeLists.txt): not checked there.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_tests_properties(lib_no_heap_symbols lib_dense_no_heap_symbols lib_lbfgsb_no_heap_symbols
    PROPERTIES DISABLED TRUE)
endif()
