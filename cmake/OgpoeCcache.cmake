# ccache, when installed, as the compiler launcher: a clean build of a tree that was built before
# (another build folder, a branch switched back, a fresh clone of the same commit) then takes the
# cached objects instead of compiling again (docs/CONTRIBUTING.md, "Build time"). Nothing changes
# where ccache is missing (CI installs none: a cold cache only costs there), and a launcher given
# on the command line wins (scripts/build-report.sh times every compile with its own).
option(OGPOE_CCACHE "Use ccache as the compiler launcher when it is installed" ON)
if(OGPOE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER AND NOT CMAKE_C_COMPILER_LAUNCHER)
  find_program(OGPOE_CCACHE_PROGRAM ccache)
  if(OGPOE_CCACHE_PROGRAM)
    # The tests' precompiled header is cacheable only with this sloppiness (ccache manual,
    # "Precompiled headers"): CMake builds the header just before its users, so its time stamps
    # are new, and its object depends on the macros the header defines. The base directory makes
    # the paths inside the clone relative, so that another clone of the same commit hits too.
    set(ogpoe_ccache env
        CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} ${OGPOE_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${ogpoe_ccache})
    set(CMAKE_C_COMPILER_LAUNCHER ${ogpoe_ccache})
    message(STATUS "ogpoe: compiling through ccache (${OGPOE_CCACHE_PROGRAM}; -DOGPOE_CCACHE=OFF disables)")
  endif()
endif()
