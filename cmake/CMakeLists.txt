# The installed package: fopidTargets (exported libraries and urdf2dyn), fopidConfig.cmake with
# its version file, and RobotDynamics.cmake, all under lib/cmake/fopid/.
include(CMakePackageConfigHelpers)
set(FOPID_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/fopid)

install(EXPORT fopidTargets NAMESPACE fopid:: DESTINATION ${FOPID_INSTALL_CMAKEDIR})
configure_package_config_file(fopidConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/fopidConfig.cmake
                              INSTALL_DESTINATION ${FOPID_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fopidConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fopidConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/fopidConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/RobotDynamics.cmake
        DESTINATION ${FOPID_INSTALL_CMAKEDIR})
