# ogpoe::lib — header-first algorithm library. Pure computation: Eigen 3.4 only; no OS, heap,
# exceptions or RTTI. It defines nothing in its consumers' code (no INTERFACE definitions).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The no-heap check attributes Eigen's references to the heap with a Python script.
find_package(Python3 COMPONENTS Interpreter)

add_library(ogpoe_lib INTERFACE)
add_library(ogpoe::lib ALIAS ogpoe_lib)
target_include_directories(ogpoe_lib INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ogpoe_lib INTERFACE Eigen3::Eigen ogpoe_dense ogpoe_lbfgsb)
target_compile_features(ogpoe_lib INTERFACE cxx_std_17)

# A small archive compiled once for every shape, with run-time sizes: lib/'s code like the rest
# (the no-heap check and -fstack-usage below), exported as ogpoe::<export>.
function(ogpoe_compiled_once target export source)
  add_library(${target} STATIC ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  add_library(ogpoe::${export} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${target} PRIVATE Eigen3::Eigen)
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()
# ogpoe_dense — the level-3 kernels (ogpoe/dense/level3.hpp): the bound's products reach Eigen's
# drivers through them instead of as fixed-size expressions, which GCC would instantiate again per
# shape (docs/CONTRIBUTING.md, "Build time").
ogpoe_compiled_once(ogpoe_dense dense src/dense/level3.cpp)
# ogpoe_lbfgsb — the L-BFGS-B algorithm (ogpoe/lbfgsb/workspace.hpp) for run-time sizes:
# Lbfgsb<N, Memory> only holds its arrays, so a new problem size costs nothing to compile.
ogpoe_compiled_once(ogpoe_lbfgsb lbfgsb src/lbfgsb/minimize.cpp)

# ogpoe::shapes — the shipped shapes compiled once (ogpoe/precompiled.hpp declares them extern).
# Each entry is a trainer shape DxMxRxMaxBatch and, after the colon, the expert capacities K of
# the models built on it. One translation unit per trainer shape keeps the build parallel and
# every compile small. The defaults are what the tools, runtime, tests and benchmarks use.
# OGPOE_M_SWEEP_SHAPES adds the M sweep's SARCOS shapes to the default list.
set(ogpoe_default_shapes
  "21x50x1x200:512,16;21x50x7x200:512;6x25x3x200:512,64,16;1x10x1x200:512,32;2x20x1x200:512;3x20x1x200:512")
if(OGPOE_M_SWEEP_SHAPES)
  string(APPEND ogpoe_default_shapes
    ";21x20x1x200:512;21x30x1x200:512;21x40x1x200:512;21x60x1x200:512;21x70x1x200:512")
endif()
set(OGPOE_LIB_SHAPES "${ogpoe_default_shapes}" CACHE STRING "Precompiled shapes: DxMxRxMaxBatch:K,K;...")

set(shape_headers "")
set(shape_names "")
set(shape_sources "")
foreach(entry IN LISTS OGPOE_LIB_SHAPES)
  if(NOT entry MATCHES "^([0-9]+)x([0-9]+)x([0-9]+)x([0-9]+):([0-9,]+)$")
    message(FATAL_ERROR "OGPOE_LIB_SHAPES: '${entry}' is not DxMxRxMaxBatch:K[,K...]")
  endif()
  set(OGPOE_D ${CMAKE_MATCH_1})
  set(OGPOE_M ${CMAKE_MATCH_2})
  set(OGPOE_R ${CMAKE_MATCH_3})
  set(OGPOE_N ${CMAKE_MATCH_4})
  set(OGPOE_SHAPE ${OGPOE_D}x${OGPOE_M}x${OGPOE_R}x${OGPOE_N})
  list(APPEND shape_names ${OGPOE_SHAPE}.hpp)
  string(REPLACE "," ";" ks "${CMAKE_MATCH_5}")
  set(OGPOE_MODEL_LINES "")
  set(model_definitions "")
  foreach(k IN LISTS ks)
    string(APPEND OGPOE_MODEL_LINES
      "OGPOE_MODEL_TEMPLATE(OGPOE_PREFIX, ${OGPOE_D}, ${OGPOE_M}, ${OGPOE_R}, ${k}, ${OGPOE_N})\n")
    string(APPEND model_definitions
      "template class ::ogpoe::OgpoeModel<${OGPOE_D}, ${OGPOE_M}, ${OGPOE_R}, ${k}, ${OGPOE_N}>;\n")
  endforeach()
  # ogpoe/shapes/<shape>.hpp declares the shape extern; lib/src's translation unit of the shape
  # defines it (lib/src/shape.cpp.in).
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/include/ogpoe/shapes/shape.hpp.in
    ${CMAKE_CURRENT_BINARY_DIR}/include/ogpoe/shapes/${OGPOE_SHAPE}.hpp @ONLY)
  set(shape_args "${OGPOE_D}, ${OGPOE_M}, ${OGPOE_R}, ${OGPOE_N}")
  set(OGPOE_PART_LINES "template class ::ogpoe::OnlineBound<${shape_args}>;
template class ::ogpoe::ExpertTrainer<${shape_args}>;
template class ::ogpoe::Lbfgsb<(${OGPOE_D}) * (${OGPOE_M}) + (${OGPOE_D}) + 2>;
${model_definitions}")
  set(src ${CMAKE_CURRENT_BINARY_DIR}/shapes/shape_${OGPOE_SHAPE}.cpp)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/shape.cpp.in ${src} @ONLY)
  list(APPEND shape_sources ${src})
  string(APPEND shape_headers "#include \"ogpoe/shapes/${OGPOE_SHAPE}.hpp\"\n")
endforeach()
# A changed list must not leave the headers of shapes no longer compiled behind (only those are
# removed: rewriting the others would recompile every shape).
file(GLOB old_headers RELATIVE ${CMAKE_CURRENT_BINARY_DIR}/include/ogpoe/shapes
     ${CMAKE_CURRENT_BINARY_DIR}/include/ogpoe/shapes/*.hpp)
foreach(h IN LISTS old_headers)
  if(NOT h IN_LIST shape_names)
    file(REMOVE ${CMAKE_CURRENT_BINARY_DIR}/include/ogpoe/shapes/${h})
  endif()
endforeach()
set(OGPOE_SHAPE_HEADERS "${shape_headers}")
set(OGPOE_LIB_SHAPES_BUILT "${OGPOE_LIB_SHAPES}" PARENT_SCOPE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/include/ogpoe/precompiled.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/ogpoe/precompiled.hpp @ONLY)

# -fno-exceptions -fno-rtti: what the no-heap check inspects and the bare-metal presets build.
file(GLOB OGPOE_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ogpoe_lib_objects STATIC ${OGPOE_LIB_SOURCES} ${shape_sources})
add_library(ogpoe::shapes ALIAS ogpoe_lib_objects)
set_target_properties(ogpoe_lib_objects PROPERTIES EXPORT_NAME shapes OUTPUT_NAME ogpoe_shapes)
target_link_libraries(ogpoe_lib_objects PUBLIC ogpoe_lib)
foreach(archive ogpoe_lib_objects ogpoe_dense ogpoe_lbfgsb)
  ogpoe_apply_warnings(${archive} STRICT)
  target_compile_options(${archive} PRIVATE -fno-exceptions -fno-rtti)
  # Stack frames of every compiled function (<object>.su): tests/wcet bounds the RT path's.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${archive} PRIVATE -fstack-usage)
  endif()
endforeach()
# The check reads optimised code: at -O0 (Debug) Eigen's branches that are dead at every fixed
# size are not folded away, so they still name the heap (and objdump needs minutes per object).
# AddressSanitizer instruments every allocation site and links its own allocator: the objects
# then reference the heap by construction, so the check says nothing about lib/ there.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  message(STATUS "ogpoe: no-heap symbol check skipped in Debug builds (it reads optimised code)")
elseif("${CMAKE_CXX_FLAGS} ${OGPOE_SANITIZE}" MATCHES "address")
  message(STATUS "ogpoe: no-heap symbol check skipped under AddressSanitizer (it instruments the heap)")
else()
  foreach(archive ogpoe_lib_objects ogpoe_dense ogpoe_lbfgsb)
    add_custom_command(TARGET ${archive} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP}
              -DPYTHON=${Python3_EXECUTABLE} -DARCHIVE=$<TARGET_FILE:${archive}>
              -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake
      COMMENT "Checking that lib/ references no heap or exception symbols (${archive})" VERBATIM)
  endforeach()
endif()
