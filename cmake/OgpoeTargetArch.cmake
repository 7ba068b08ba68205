# OGPOE_TARGET_ARCH: the instruction-set level of native x86-64 builds, passed as -march=<level>
# to every target (one level for all translation units: Eigen's alignment and vectorisation must
# agree across them).
#   auto (default)  x86-64-v3 (AVX2 + FMA) when the compiler accepts it and this machine runs it,
#                   else the compiler's default; the dense products of the sparse-GP bound and
#                   predict() are about twice as fast with 4-wide FMA (docs/wcet.md).
#   <level>         any -march value, e.g. x86-64, x86-64-v2, native.
#   none            the compiler's default.
# Cross builds (aarch64, cortex-m7) take their flags from the toolchain files instead.
set(OGPOE_TARGET_ARCH "auto" CACHE STRING "x86-64 -march level: auto | none | <level>")

set(OGPOE_MARCH "")
if(NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  if(OGPOE_TARGET_ARCH STREQUAL "auto")
    set(_probe_dir ${CMAKE_BINARY_DIR}/CMakeFiles/ogpoe_arch_probe)
    file(WRITE ${_probe_dir}/probe.cpp [=[
int main() {
  __builtin_cpu_init();
  return (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
          __builtin_cpu_supports("bmi2")) ? 0 : 1;
}
]=])
    try_run(_run_result _compile_ok ${_probe_dir}/build ${_probe_dir}/probe.cpp
            COMPILE_DEFINITIONS -march=x86-64-v3)
    if(_compile_ok AND "${_run_result}" STREQUAL "0")
      set(OGPOE_MARCH "x86-64-v3")
    endif()
  elseif(NOT OGPOE_TARGET_ARCH STREQUAL "none" AND NOT OGPOE_TARGET_ARCH STREQUAL "")
    set(OGPOE_MARCH "${OGPOE_TARGET_ARCH}")
  endif()
endif()

if(OGPOE_MARCH)
  add_compile_options(-march=${OGPOE_MARCH})
  message(STATUS "ogpoe: -march=${OGPOE_MARCH} (OGPOE_TARGET_ARCH=${OGPOE_TARGET_ARCH})")
else()
  message(STATUS "ogpoe: compiler-default instruction set (OGPOE_TARGET_ARCH=${OGPOE_TARGET_ARCH})")
endif()
