# tests/consumer — an out-of-tree project that uses an installed ogpoe package the way an
# application would: find_package(ogpoe), then ogpoe::shapes (the precompiled archive) or
# ogpoe::lib (header-only). It is NOT part of the main build (tests/CMakeLists.txt does not add
# it); scripts/consumer-check.sh installs a lib-only build and builds and runs this against it:
#   cmake -S tests/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build/consumer && build/consumer/consumer_shapes && build/consumer/consumer_header_only
# The install must hold the shape 1x10x1x200 with K=32 (OGPOE_LIB_SHAPES=1x10x1x200:32, or the
# default shape list, which contains 1x10x1x200:512,32).
cmake_minimum_required(VERSION 3.25)
project(ogpoe_consumer LANGUAGES CXX)

find_package(ogpoe 0.1 REQUIRED)
message(STATUS "ogpoe ${ogpoe_VERSION} from ${ogpoe_DIR}; precompiled shapes: ${ogpoe_SHAPES}")

# The package must not define anything in a consumer's code: no usage-requirement definitions
# and no -D in its usage-requirement options (main_header_only.cpp checks the preprocessor too).
foreach(target ogpoe::lib ogpoe::shapes)
  get_target_property(defs ${target} INTERFACE_COMPILE_DEFINITIONS)
  if(defs)
    message(FATAL_ERROR "${target} sets INTERFACE_COMPILE_DEFINITIONS: ${defs}")
  endif()
  get_target_property(opts ${target} INTERFACE_COMPILE_OPTIONS)
  if(opts MATCHES "(^|;)-D")
    message(FATAL_ERROR "${target} passes definitions in INTERFACE_COMPILE_OPTIONS: ${opts}")
  endif()
endforeach()
if(NOT ogpoe_SHAPES MATCHES "(^|;)1x10x1x200:([0-9]+,)*32(,|;|$)")
  message(FATAL_ERROR "the installed ogpoe::shapes has no 1x10x1x200 model with K=32 "
                      "(ogpoe_SHAPES: ${ogpoe_SHAPES})")
endif()

# The precompiled shape: ogpoe/shapes/1x10x1x200.hpp declares it extern, the archive defines it.
add_executable(consumer_shapes main.cpp)
target_link_libraries(consumer_shapes PRIVATE ogpoe::shapes)

# Header-only, a shape that is not precompiled.
add_executable(consumer_header_only main_header_only.cpp)
target_link_libraries(consumer_header_only PRIVATE ogpoe::lib)

foreach(exe consumer_shapes consumer_header_only)
  target_compile_options(${exe} PRIVATE -Wall -Wextra -Wpedantic)
endforeach()

enable_testing()
add_test(NAME consumer_shapes COMMAND consumer_shapes)
add_test(NAME consumer_header_only COMMAND consumer_header_only)
