# find_package(ogpoe) after `cmake --install`: exports
#   ogpoe::lib     the headers (INTERFACE), Eigen3, ogpoe::dense and ogpoe::lbfgsb; defines nothing
#                  in the consumer's code
#   ogpoe::dense   libogpoe_dense.a, the level-3 kernels every shape's bound calls (compiled once)
#   ogpoe::lbfgsb  libogpoe_lbfgsb.a, the L-BFGS-B algorithm for every size (compiled once)
#   ogpoe::shapes  libogpoe_shapes.a, the precompiled shapes (ogpoe/shapes/<shape>.hpp)
# Headers: lib/include (without the *.in templates) and lib/'s generated include dir
# (ogpoe/precompiled.hpp, ogpoe/shapes/<D>x<M>x<R>x<N>.hpp), both into <prefix>/include.
# tests/consumer is the out-of-tree consumer; scripts/consumer-check.sh builds it against an
# install.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_target_property(ogpoe_lib_source_dir ogpoe_lib SOURCE_DIR)
get_target_property(ogpoe_lib_binary_dir ogpoe_lib BINARY_DIR)
install(DIRECTORY ${ogpoe_lib_source_dir}/include/ ${ogpoe_lib_binary_dir}/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")

# ogpoe_lib_objects links ogpoe_strict_warnings (and through it ogpoe_warnings) PRIVATE. For a
# static library CMake records private dependencies as $<LINK_ONLY:...> in the exported
# INTERFACE_LINK_LIBRARIES (they might carry link items), so they must be in the export set.
# They are exported under ogpoe::internal_*; being LINK_ONLY, their compile options (-Werror,
# -Wconversion, ...) never reach a consumer's compile line, and they carry no link items, so a
# consumer's link line is unchanged too. (The alternative, $<BUILD_INTERFACE:...> around the
# dependency, belongs in ogpoe_apply_warnings and would change every target that uses it.)
# ogpoe_lib is exported as ogpoe::lib, the name of its build-tree alias (ogpoe_lib_objects has
# EXPORT_NAME shapes in lib/CMakeLists.txt).
set_target_properties(ogpoe_lib PROPERTIES EXPORT_NAME lib)
set_target_properties(ogpoe_warnings PROPERTIES EXPORT_NAME internal_warnings)
set_target_properties(ogpoe_strict_warnings PROPERTIES EXPORT_NAME internal_strict_warnings)
# The archive's code is compiled with -march=${OGPOE_MARCH} (cmake/OgpoeTargetArch.cmake, a
# directory-wide option that is no usage requirement). It changes Eigen's static alignment
# (EIGEN_MAX_STATIC_ALIGN_BYTES 32 with AVX, 16 without) and so the layout of every model: a
# consumer compiled without it links members that use other offsets than its own code
# (OgpoeModel<1, 10, 1, 32, 200>: 216736 bytes with x86-64-v3, 215072 without; add_batch returns
# Ok and samples() stays 0). So the installed ogpoe::shapes carries the level it was built with
# (a compile option, no definition); in the build tree every target has it already. ogpoe::lib
# carries nothing: its consumers compile every template they use themselves.
# libogpoe_dense.a and libogpoe_lbfgsb.a, which ogpoe::lib links, are compiled for the same
# level: their callers' layouts do not depend on it (they take plain pointers), but their
# instructions do.
if(OGPOE_MARCH)
  target_compile_options(ogpoe_lib_objects INTERFACE $<INSTALL_INTERFACE:-march=${OGPOE_MARCH}>)
endif()
install(TARGETS ogpoe_lib ogpoe_dense ogpoe_lbfgsb ogpoe_lib_objects ogpoe_warnings ogpoe_strict_warnings
  EXPORT ogpoeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT ogpoeTargets NAMESPACE ogpoe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)

# ogpoeConfig.cmake reports the shapes libogpoe_shapes.a holds (ogpoe_SHAPES).
set(OGPOE_INSTALLED_SHAPES "${OGPOE_LIB_SHAPES_BUILT}")
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ogpoeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ogpoeConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)
# Not ARCH_INDEPENDENT any more: the package holds a static library built for one target.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ogpoeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ogpoeConfig.cmake ${PROJECT_BINARY_DIR}/ogpoeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)
