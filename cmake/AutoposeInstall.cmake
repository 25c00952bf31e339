# Installs libraries, headers, tools and a CMake package so that a downstream project can
#   find_package(autopose REQUIRED)  and link  autopose::registration  (etc.).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(_autopose_targets GLOBAL PROPERTY AUTOPOSE_EXPORTED_TARGETS)
install(TARGETS ${_autopose_targets} EXPORT autoposeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT autoposeTargets NAMESPACE autopose:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autopose)

configure_package_config_file(cmake/autoposeConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/autoposeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autopose)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/autoposeConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/autoposeConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/autoposeConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autopose)
