# WCET evidence (issue 10, docs/wcet.md): the RT-path TU with -fstack-usage, the harness, the
# callgrind probe and the bound tests.
find_package(Threads REQUIRED)

# The RT-path entry points, alone in their TU so that its .su file lists only them and their
# non-inlined callees. Same flags as lib/ (STRICT, no exceptions/RTTI).
add_library(ogpoe_wcet_rt STATIC rt_path.cpp)
target_link_libraries(ogpoe_wcet_rt PUBLIC ogpoe::lib ogpoe::shapes)
target_include_directories(ogpoe_wcet_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ogpoe_wcet_rt PRIVATE -fstack-usage -fno-exceptions -fno-rtti)
# Same Eigen configuration in every TU of the programs below (ODR), as the test programs use.
target_compile_definitions(ogpoe_wcet_rt PUBLIC EIGEN_RUNTIME_NO_MALLOC)
# Not STRICT: ogpoe_model.hpp is not -Wsign-conversion clean yet (int-sized arrays; reported).
ogpoe_apply_warnings(ogpoe_wcet_rt)
# GCC writes <object stem>.su next to the object file.
# The library code they call is compiled in ogpoe::shapes (lib/CMakeLists.txt, -fstack-usage).
set(lib_su ${PROJECT_BINARY_DIR}/lib/CMakeFiles/ogpoe_lib_objects.dir/shapes)
set(OGPOE_WCET_SU_FILE "${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/ogpoe_wcet_rt.dir/rt_path.cpp.su")
foreach(shape 21x50x1x200 6x25x3x200)  # one translation unit per shape (lib/src/shape.cpp.in)
  string(APPEND OGPOE_WCET_SU_FILE "|${lib_su}/shape_${shape}.cpp.su")
endforeach()
# The level-3 kernels the bound calls (ogpoe::dense) and the L-BFGS-B algorithm (ogpoe::lbfgsb).
string(APPEND OGPOE_WCET_SU_FILE
  "|${PROJECT_BINARY_DIR}/lib/CMakeFiles/ogpoe_dense.dir/src/dense/level3.cpp.su"
  "|${PROJECT_BINARY_DIR}/lib/CMakeFiles/ogpoe_lbfgsb.dir/src/lbfgsb/minimize.cpp.su")

add_library(ogpoe_wcet_fixtures STATIC fixtures.cpp)
target_link_libraries(ogpoe_wcet_fixtures PUBLIC ogpoe_wcet_rt)
ogpoe_apply_warnings(ogpoe_wcet_fixtures)

# The harness: timing in three conditions, training steps, memory report. Not a ctest timing test;
# `--smoke` (functional, no timing claims) is registered so that aarch64 runs it under qemu.
add_executable(ogpoe_wcet_harness harness.cpp)
target_link_libraries(ogpoe_wcet_harness PRIVATE ogpoe_wcet_fixtures ogpoe_test_support
                                                  Threads::Threads)
target_compile_definitions(ogpoe_wcet_harness PRIVATE OGPOE_WCET_SU_FILE="${OGPOE_WCET_SU_FILE}")
ogpoe_apply_warnings(ogpoe_wcet_harness)
add_test(NAME ogpoe_wcet_harness_smoke COMMAND ogpoe_wcet_harness --smoke)
set_tests_properties(ogpoe_wcet_harness_smoke PROPERTIES LABELS wcet TIMEOUT 300)

# The callgrind probe: runs one entry point a given number of times on the deterministic fixture.
# Immediate binding keeps the dynamic linker's lazy symbol resolution out of the counted calls.
add_executable(ogpoe_wcet_probe probe.cpp)
target_link_libraries(ogpoe_wcet_probe PRIVATE ogpoe_wcet_fixtures)
target_link_options(ogpoe_wcet_probe PRIVATE -Wl,-z,now)
ogpoe_apply_warnings(ogpoe_wcet_probe)

ogpoe_add_gtest_dir(wcet LIBS ogpoe_wcet_fixtures)
set(OGPOE_WCET_SANITIZED 0)
if(OGPOE_SANITIZE)
  set(OGPOE_WCET_SANITIZED 1)
endif()
set(OGPOE_WCET_CROSS 0)
if(CMAKE_CROSSCOMPILING)
  set(OGPOE_WCET_CROSS 1)
endif()
target_compile_definitions(ogpoe_wcet_test_callgrind PRIVATE
  OGPOE_WCET_PROBE="$<TARGET_FILE:ogpoe_wcet_probe>"
  OGPOE_WCET_RECORDED="${CMAKE_CURRENT_SOURCE_DIR}/callgrind_recorded.txt"
  OGPOE_WCET_CROSS=${OGPOE_WCET_CROSS} OGPOE_WCET_SANITIZED=${OGPOE_WCET_SANITIZED})
add_dependencies(ogpoe_wcet_test_callgrind ogpoe_wcet_probe)
target_compile_definitions(ogpoe_wcet_test_memory_bounds PRIVATE
  OGPOE_WCET_SU_FILE="${OGPOE_WCET_SU_FILE}")
