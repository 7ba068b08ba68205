# Warnings as errors for every project target; the stricter set is mandatory for lib/.
add_library(ogpoe_warnings INTERFACE)
target_compile_options(ogpoe_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX,C>:-Wall -Wextra -Wpedantic -Werror>)

add_library(ogpoe_strict_warnings INTERFACE)
target_link_libraries(ogpoe_strict_warnings INTERFACE ogpoe_warnings)
target_compile_options(ogpoe_strict_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX,C>:-Wconversion -Wsign-conversion -Wshadow -Wdouble-promotion
  -Wcast-align -Wnull-dereference -Wformat=2>)

# ogpoe_apply_warnings(<target> [STRICT])
function(ogpoe_apply_warnings target)
  cmake_parse_arguments(ARG "STRICT" "" "" ${ARGN})
  if(ARG_STRICT)
    target_link_libraries(${target} PRIVATE ogpoe_strict_warnings)
  else()
    target_link_libraries(${target} PRIVATE ogpoe_warnings)
  endif()
endfunction()
