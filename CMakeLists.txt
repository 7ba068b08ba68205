cmake_minimum_required(VERSION 3.25)
project(ogpoe VERSION 0.1.0 LANGUAGES CXX C)

# Online generalized product of GP experts: fixed-memory library, runtime, HAL, simulation.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# OGPOE_LIB_ONLY: bare-metal builds (cortex-m7) compile lib/ and nothing that needs an OS.
option(OGPOE_LIB_ONLY "Build only lib/ (bare-metal targets)" OFF)
option(OGPOE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OGPOE_BUILD_BENCHMARKS "Build the Google Benchmark benchmarks" ON)
option(OGPOE_SANITIZE "Sanitizers for every target: address,undefined | thread | empty" "")
set(OGPOE_SANITIZE "" CACHE STRING "Sanitizers: address,undefined | thread | empty")
# Folder names (hal, runtime, sim/<part>, tests/<layer>) to leave out, e.g. "runtime;hil".
set(OGPOE_EXCLUDE_COMPONENTS "" CACHE STRING "Component folders to skip")
# The research M sweep (docs/results/sarcos.md Fig. 3, robots.md's lambda x M table) needs the
# SARCOS shape at M = 20, 30, 40, 60 and 70: five more model shapes in lib/, ogpoe-stream and
# ogpoe-sarcos, about a fifth of a clean build (docs/CONTRIBUTING.md, "Build time"). Off by
# default; scripts/sarcos.sh and the robots scripts switch it on in their own build folders.
option(OGPOE_M_SWEEP_SHAPES "Also build the D = 21 shapes at M = 20..70 (the M sweep)" OFF)

include(OgpoeCcache)
include(OgpoeWarnings)
include(OgpoeSanitizers)
include(OgpoeTargetArch)

add_subdirectory(lib)

if(NOT OGPOE_LIB_ONLY)
  find_package(Threads REQUIRED)
  foreach(dir hal runtime sim)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST OGPOE_EXCLUDE_COMPONENTS)
      add_subdirectory(${dir})
    endif()
  endforeach()
  # ogpoe-robot needs the runtime, the HAL and the CTR experiment code (sim/experiments).
  if(TARGET ogpoe_ctr_experiments AND NOT "robot" IN_LIST OGPOE_EXCLUDE_COMPONENTS)
    add_subdirectory(runtime/robot)
  endif()
  if(OGPOE_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()

include(OgpoeFormat)
include(OgpoeInstall)
