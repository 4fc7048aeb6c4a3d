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
