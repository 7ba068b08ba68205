# ogpoe::hal — HAL interfaces (hal/include/ogpoe/hal), Linux (SocketCAN, termios, clock),
# in-process simulated and null implementations, and the protocol code on top of them
# (hal/canopen: CiA 402 master, hal/ndi: NDI combined-API tracker client).
file(GLOB OGPOE_HAL_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/null/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/canopen/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ndi/*.cpp)
add_library(ogpoe_hal STATIC ${OGPOE_HAL_SOURCES})
add_library(ogpoe::hal ALIAS ogpoe_hal)
target_include_directories(ogpoe_hal PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(ogpoe_hal PUBLIC cxx_std_17)
target_link_libraries(ogpoe_hal PUBLIC Threads::Threads)
# The HAL is RT-path code: same strict warnings as lib/, no exceptions or RTTI.
ogpoe_apply_warnings(ogpoe_hal STRICT)
target_compile_options(ogpoe_hal PRIVATE -fno-exceptions)
# UBSan's vptr check needs the typeinfo of the HAL's polymorphic classes (debug preset).
if(NOT OGPOE_SANITIZE MATCHES "undefined")
  target_compile_options(ogpoe_hal PRIVATE -fno-rtti)
endif()
set_target_properties(ogpoe_hal PROPERTIES POSITION_INDEPENDENT_CODE ON)
