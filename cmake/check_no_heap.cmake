# Fails when an archive's objects reference the heap or exceptions.
# Usage: cmake -DNM=<nm> -DARCHIVE=<lib.a> [-DOBJDUMP=<objdump> -DPYTHON=<python3>] -P check_no_heap.cmake
# Eigen's level-3 product drivers always reference malloc/free for a fallback that fixed-size
# blocking never takes, so a bare symbol list cannot pass lib/. Given OBJDUMP and PYTHON, a hit is
# handed to check_no_heap.py, which follows the call graph and accepts only that fallback.
execute_process(COMMAND ${NM} -C -u ${ARCHIVE} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm failed on ${ARCHIVE}")
endif()
set(forbidden "malloc" "calloc" "realloc" "free" "operator new" "operator delete"
  "__cxa_throw" "__cxa_allocate_exception" "__cxa_begin_catch" "posix_memalign" "aligned_alloc")
string(REPLACE "\n" ";" lines "${undefined}")
set(hits "")
foreach(line IN LISTS lines)
  string(STRIP "${line}" line)
  string(REGEX REPLACE "^U +" "" symbol "${line}")
  foreach(name IN LISTS forbidden)
    if(symbol STREQUAL name OR symbol MATCHES "^${name}\\(" OR symbol MATCHES "^${name}\\[\\]\\(")
      list(APPEND hits "${symbol}")
    endif()
  endforeach()
endforeach()
if(hits AND OBJDUMP AND PYTHON)
  execute_process(COMMAND ${PYTHON} ${CMAKE_CURRENT_LIST_DIR}/check_no_heap.py
                          --nm ${NM} --objdump ${OBJDUMP} ${ARCHIVE}
    OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  string(STRIP "${out}${err}" out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${out}")
  endif()
  message(STATUS "${out}")
  return()
endif()
if(hits)
  list(REMOVE_DUPLICATES hits)
  message(FATAL_ERROR "lib/ must not use the heap or exceptions; ${ARCHIVE} references: ${hits}")
endif()
message(STATUS "no-heap check passed: ${ARCHIVE}")
