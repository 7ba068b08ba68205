# sim/: simulated robots and devices, the stream tool, benchmarks and experiment drivers.
# Every sim/<part>/ with a CMakeLists.txt is built (ctr, devices, stream, sarcos, experiments, ...).
file(GLOB sim_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS sim_dirs)
  get_filename_component(name ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT name IN_LIST OGPOE_EXCLUDE_COMPONENTS)
    add_subdirectory(${dir})
  endif()
endforeach()
