# Warnings as errors for every project target; the stricter set is mandatory for lib/.
add_library(ogpoe_warnings INTERFACE)
target_compile_options(ogpoe_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX,C>:-Wall -Wextra -Wpedantic -Werror>
  # GCC 12's -Wmaybe-uninitialized reports Eigen's AVX loads of fully initialised matrices with a
  # fixed maximum and a dynamic size (blocks of the batch storage) as uninitialised: a known false
  # positive of its middle end, so it is off for GCC; clang keeps
  # -Wuninitialized/-Wsometimes-uninitialized through -Wall.
  $<$<AND:$<COMPILE_LANGUAGE:CXX,C>,$<CXX_COMPILER_ID:GNU>>:-Wno-maybe-uninitialized>)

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
