find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per module (tests/<module>/CMakeLists.txt calls ctrlkit_add_test_suite); benchmarks are
# not tests and are added from the top level.
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child IN LISTS children)
  if(child STREQUAL "package" AND NOT CTRLKIT_TEST_PACKAGING)
    continue()
  endif()
  if(NOT child STREQUAL "benchmarks" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
