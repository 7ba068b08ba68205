# GoogleTest suites (tests/<layer>/test_*.cpp, one executable per file) and benchmarks (tests/bench).
include(OgpoeTestDeps)

# OBJECT library: the allocator interposer must be linked into every test even if unreferenced.
add_library(ogpoe_test_support OBJECT support/alloc_counter.cpp)
target_include_directories(ogpoe_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
ogpoe_apply_warnings(ogpoe_test_support)

# The headers every test parses (GoogleTest and Eigen: 2-3 s of each test's compile) are parsed
# once, into one precompiled header that every test program reuses (docs/CONTRIBUTING.md, "Build
# time"). Its flags are the tests' own
# (same definitions, warnings and libraries), so GCC accepts it everywhere; -Winvalid-pch under
# -Werror turns a mismatch into an error instead of a silent re-parse. The aarch64 preset builds
# without it (CMAKE_DISABLE_PRECOMPILE_HEADERS), which keeps every test's own includes complete.
add_library(ogpoe_test_pch OBJECT support/pch_anchor.cpp)
target_link_libraries(ogpoe_test_pch PRIVATE ogpoe::lib ogpoe::shapes GTest::gtest Threads::Threads)
target_compile_definitions(ogpoe_test_pch PRIVATE EIGEN_RUNTIME_NO_MALLOC
  OGPOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ogpoe_apply_warnings(ogpoe_test_pch)
target_precompile_headers(ogpoe_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense>)

# ogpoe_add_gtest(<name> SOURCES <files> [LIBS <targets>] [LABELS <labels>] [TIMEOUT <s>])
function(ogpoe_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ogpoe::lib ogpoe::shapes ogpoe_test_support GTest::gtest_main Threads::Threads ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC
    OGPOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ogpoe_apply_warnings(${name})
  target_precompile_headers(${name} REUSE_FROM ogpoe_test_pch)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# ogpoe_add_gtest_dir(<label>): every test_*.cpp of the current directory becomes a test program.
function(ogpoe_add_gtest_dir label)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src IN LISTS tests)
    get_filename_component(stem ${src} NAME_WE)
    ogpoe_add_gtest(ogpoe_${label}_${stem} SOURCES ${src} LIBS ${ARG_LIBS} LABELS ${label})
  endforeach()
endfunction()

# Every tests/<layer>/ with a CMakeLists.txt (lib, hal, runtime, ctr, sim, hil, wcet, ...).
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS test_dirs)
  get_filename_component(name ${dir} NAME)
  # tests/consumer is a separate project built against the installed tree
  # (scripts/consumer-check.sh), not part of this build.
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT name STREQUAL "bench"
     AND NOT name STREQUAL "consumer"
     AND NOT name IN_LIST OGPOE_EXCLUDE_COMPONENTS)
    add_subdirectory(${dir})
  endif()
endforeach()
if(OGPOE_BUILD_BENCHMARKS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(bench)
endif()
