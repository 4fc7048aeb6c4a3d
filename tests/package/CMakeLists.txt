# Packaging cannot rot: every public header compiles on its own, and a consumer project builds
# against an installed ctrlkit (find_package) and against the source tree (add_subdirectory).

# ---- self-containment: one generated translation unit per public header --------------------------
file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/ctrlkit/*.hpp)
set(core_units "")
set(simulation_units "")
# Umbrella headers only include module headers that are checked here one by one; compiling them alone
# again costs minutes (ctrlkit.hpp is every module at once) and examples/control/quickstart.cpp
# builds the top umbrella anyway.
list(FILTER headers EXCLUDE REGEX "^ctrlkit/[a-z_]+\\.hpp$")
list(FILTER headers EXCLUDE REGEX "^ctrlkit/identification/[a-z_]+\\.hpp$")
list(APPEND headers ctrlkit/version.hpp)
foreach(header IN LISTS headers)
  string(MAKE_C_IDENTIFIER ${header} id)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/self_contained/${id}.cpp)
  file(CONFIGURE OUTPUT ${unit} CONTENT "#include <${header}>\n#include <${header}>  // include guard\n")
  if(header MATCHES "^ctrlkit/simulation")
    list(APPEND simulation_units ${unit})
  else()
    list(APPEND core_units ${unit})
  endif()
endforeach()
add_library(ctrlkit_self_contained_headers OBJECT ${core_units})
target_link_libraries(ctrlkit_self_contained_headers PRIVATE ctrlkit::ctrlkit)
target_compile_options(ctrlkit_self_contained_headers PRIVATE ${CTRLKIT_WARNINGS} -O0)
if(TARGET ctrlkit::simulation AND simulation_units)
  add_library(ctrlkit_self_contained_simulation_headers OBJECT ${simulation_units})
  target_link_libraries(ctrlkit_self_contained_simulation_headers PRIVATE ctrlkit::simulation)
  target_compile_options(ctrlkit_self_contained_simulation_headers PRIVATE ${CTRLKIT_WARNINGS} -O0)
endif()

# ---- install into a temporary prefix, then build a consumer both ways ------------------------------
# The consumers are built with the user's compiler (CTRLKIT_USER_CXX, g++), as a user would.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install-prefix)
set(with_simulation OFF)
if(TARGET ctrlkit::simulation)
  set(with_simulation ON)
endif()

add_test(NAME package.install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP ctrlkit_installed LABELS package)

add_test(NAME package.find_package
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer-find-package
                 --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${prefix} -DCONSUMER_USE=find_package
                                 -DCONSUMER_WITH_SIMULATION=${with_simulation}
                                 -DCMAKE_CXX_COMPILER=${CTRLKIT_USER_CXX}
                 --test-command consumer)
set_tests_properties(package.find_package PROPERTIES FIXTURES_REQUIRED ctrlkit_installed LABELS package)

add_test(NAME package.add_subdirectory
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer-add-subdirectory
                 --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCONSUMER_USE=add_subdirectory -DCTRLKIT_SOURCE=${PROJECT_SOURCE_DIR}
                                 -DCONSUMER_WITH_SIMULATION=${with_simulation}
                                 -DCMAKE_CXX_COMPILER=${CTRLKIT_USER_CXX}
                 --test-command consumer)
set_tests_properties(package.add_subdirectory PROPERTIES LABELS package)

# Without SUNDIALS in the search path, asking for the simulation component must fail cleanly.
add_test(NAME package.missing_component_fails_cleanly
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${prefix} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_component_error.cmake)
set_tests_properties(package.missing_component_fails_cleanly PROPERTIES
                     FIXTURES_REQUIRED ctrlkit_installed LABELS package)

# The README's example is the compiled examples/control/quickstart.cpp, character for character.
add_test(NAME package.readme_example_in_sync
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_in_sync.cmake)
set_tests_properties(package.readme_example_in_sync PROPERTIES LABELS package)

# pkg-config: the installed ctrlkit.pc compiles the consumer against the install tree.
add_test(NAME package.pkg_config
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${prefix} -DCXX=${CTRLKIT_USER_CXX} -DVERSION=${PROJECT_VERSION}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer/main.cpp
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-pkg-config
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/pkg_config_check.cmake)
set_tests_properties(package.pkg_config PROPERTIES FIXTURES_REQUIRED ctrlkit_installed LABELS package)

# Layering (docs/architecture.md): no header includes a module above its layer; the fixture, which
# breaks it on purpose, shows that the check can fail.
add_test(NAME package.layering
         COMMAND ${CMAKE_COMMAND} -DINCLUDE=${PROJECT_SOURCE_DIR}/include -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.cmake)
add_test(NAME package.layering_detects_violation
         COMMAND ${CMAKE_COMMAND} -DINCLUDE=${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.cmake)
set_tests_properties(package.layering PROPERTIES LABELS package)
set_tests_properties(package.layering_detects_violation PROPERTIES LABELS package
  PASS_REGULAR_EXPRESSION "breaks_layering.hpp: includes <ctrlkit/control/feedback_linearization.hpp>, but 'identification/sindy' may include only: core")
