# Cortex-M7 size report of the predict path (docs/wcet.md, "Cross targets"). A standalone project
# configured with the cortex-m7 toolchain file by `scripts/wcet.sh --m7`:
#   ogpoe_wcet_m7_rt      rt_path.cpp (every RT/training entry point) as an object library
#   ogpoe_wcet_m7_predict a bare-metal image whose only work is predict() at both shapes, linked
#                         with --gc-sections: its .text is the predict path with libm.
cmake_minimum_required(VERSION 3.25)
project(ogpoe_wcet_m7 LANGUAGES CXX C)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(OGPOE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../..)
list(APPEND CMAKE_MODULE_PATH ${OGPOE_ROOT}/cmake)
include(OgpoeWarnings)
add_subdirectory(${OGPOE_ROOT}/lib ${CMAKE_CURRENT_BINARY_DIR}/lib)

add_library(ogpoe_wcet_m7_rt STATIC ../rt_path.cpp)
target_include_directories(ogpoe_wcet_m7_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ogpoe_wcet_m7_rt PUBLIC ogpoe::lib)
target_compile_options(ogpoe_wcet_m7_rt PRIVATE -fstack-usage -Wno-psabi)
ogpoe_apply_warnings(ogpoe_wcet_m7_rt)

add_executable(ogpoe_wcet_m7_predict predict_image.cpp)
target_link_libraries(ogpoe_wcet_m7_predict PRIVATE ogpoe_wcet_m7_rt)
ogpoe_apply_warnings(ogpoe_wcet_m7_predict)
