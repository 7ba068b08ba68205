# ogpoe-stream: learns online from a CSV stream and evaluates on a test CSV (stable interface,
# docs/stream.md). Shapes are compile-time: one translation unit per DxMxR in OGPOE_STREAM_SHAPES.
set(OGPOE_STREAM_SHAPES "1x10x1;21x20x1;21x30x1;21x40x1;21x50x1;21x60x1;21x70x1;6x25x3;2x20x1;3x20x1"
    CACHE STRING "ogpoe-stream shapes, DxMxR;DxMxR;...")

set(shape_sources "")
set(shape_decls "")
set(shape_table "")
foreach(shape IN LISTS OGPOE_STREAM_SHAPES)
  if(NOT shape MATCHES "^([0-9]+)x([0-9]+)x([0-9]+)$")
    message(FATAL_ERROR "OGPOE_STREAM_SHAPES: '${shape}' is not DxMxR")
  endif()
  set(OGPOE_D ${CMAKE_MATCH_1})
  set(OGPOE_M ${CMAKE_MATCH_2})
  set(OGPOE_R ${CMAKE_MATCH_3})
  set(src ${CMAKE_CURRENT_BINARY_DIR}/shape_${shape}.cpp)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/shape.cpp.in ${src} @ONLY)
  list(APPEND shape_sources ${src})
  string(APPEND shape_decls "int run_stream_${OGPOE_D}x${OGPOE_M}x${OGPOE_R}(const StreamArgs&, const StreamData&);\n")
  string(APPEND shape_table "  {${OGPOE_D}, ${OGPOE_M}, ${OGPOE_R}, &run_stream_${OGPOE_D}x${OGPOE_M}x${OGPOE_R}},\n")
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/shape_table.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/shape_table.hpp @ONLY)

add_library(ogpoe_stream_core STATIC stream_io.cpp)
target_include_directories(ogpoe_stream_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogpoe_stream_core PUBLIC ogpoe::lib)
ogpoe_apply_warnings(ogpoe_stream_core)

add_executable(ogpoe-stream stream_main.cpp ${shape_sources})
target_include_directories(ogpoe-stream PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ogpoe-stream PRIVATE ogpoe_stream_core ogpoe::shapes)
ogpoe_apply_warnings(ogpoe-stream)
