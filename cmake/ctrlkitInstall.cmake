# Install rules and the relocatable package files for find_package(ctrlkit).
include(CMakePackageConfigHelpers)

set(CTRLKIT_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/ctrlkit)

install(DIRECTORY include/ctrlkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ctrlkit EXPORT ctrlkitTargets)
install(EXPORT ctrlkitTargets NAMESPACE ctrlkit:: DESTINATION ${CTRLKIT_CMAKE_DIR})
if(TARGET ctrlkit_simulation)
  install(TARGETS ctrlkit_simulation EXPORT ctrlkitSimulationTargets)
  install(EXPORT ctrlkitSimulationTargets NAMESPACE ctrlkit:: DESTINATION ${CTRLKIT_CMAKE_DIR})
endif()

configure_package_config_file(cmake/ctrlkitConfig.cmake.in ${PROJECT_BINARY_DIR}/ctrlkitConfig.cmake
                              INSTALL_DESTINATION ${CTRLKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ctrlkitConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/ctrlkitConfig.cmake ${PROJECT_BINARY_DIR}/ctrlkitConfigVersion.cmake
        DESTINATION ${CTRLKIT_CMAKE_DIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/ctrlkit)

# pkg-config: ctrlkit.pc describes the core (Eigen only; compile with -std=c++20 or later). It is
# relocatable: the prefix is found from the .pc file's own folder. Header-only, so it goes to the
# architecture-independent share/pkgconfig.
set(CTRLKIT_PC_DIR ${CMAKE_INSTALL_DATADIR}/pkgconfig)
if(IS_ABSOLUTE "${CTRLKIT_PC_DIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(CTRLKIT_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(CTRLKIT_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH to_prefix "/prefix/${CTRLKIT_PC_DIR}" "/prefix")
  string(REGEX REPLACE "/$" "" to_prefix "${to_prefix}")
  set(CTRLKIT_PC_PREFIX "\${pcfiledir}/${to_prefix}")
  set(CTRLKIT_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(cmake/ctrlkit.pc.in ${PROJECT_BINARY_DIR}/ctrlkit.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/ctrlkit.pc DESTINATION ${CTRLKIT_PC_DIR})
