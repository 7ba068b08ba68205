# find_package(ogpoe) after `cmake --install`: exports ogpoe::lib (header-only, Eigen3 only).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ogpoe_lib EXPORT ogpoeTargets)
install(EXPORT ogpoeTargets NAMESPACE ogpoe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ogpoeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ogpoeConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ogpoeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/ogpoeConfig.cmake ${PROJECT_BINARY_DIR}/ogpoeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ogpoe)
