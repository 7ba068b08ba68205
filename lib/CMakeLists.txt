# ogpoe::lib — header-first algorithm library. Pure computation: Eigen 3.4 only; no OS, heap,
# exceptions or RTTI.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(ogpoe_lib INTERFACE)
add_library(ogpoe::lib ALIAS ogpoe_lib)
target_include_directories(ogpoe_lib INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ogpoe_lib INTERFACE Eigen3::Eigen)
target_compile_features(ogpoe_lib INTERFACE cxx_std_17)
# Capacity-sized matrices (e.g. the L-BFGS-B workspace at N=1073) are larger than Eigen's default
# 128 KiB guard. They live inside objects the caller places (static, member or worker stack); the
# library never builds such temporaries on the stack.
target_compile_definitions(ogpoe_lib INTERFACE EIGEN_STACK_ALLOCATION_LIMIT=16777216)

# ogpoe_lib_objects: the library's templates instantiated at the paper's shapes, compiled with
# -fno-exceptions -fno-rtti. It is what the no-heap check inspects and what the bare-metal presets
# build; applications keep using the header-only ogpoe::lib.
file(GLOB OGPOE_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ogpoe_lib_objects STATIC ${OGPOE_LIB_SOURCES})
target_link_libraries(ogpoe_lib_objects PUBLIC ogpoe_lib)
ogpoe_apply_warnings(ogpoe_lib_objects STRICT)
target_compile_options(ogpoe_lib_objects PRIVATE -fno-exceptions -fno-rtti)
add_custom_command(TARGET ogpoe_lib_objects POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_lib_objects>
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake
  COMMENT "Checking that lib/ references no heap or exception symbols" VERBATIM)
