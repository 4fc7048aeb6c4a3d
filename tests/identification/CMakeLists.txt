# One test executable per identification module (each sub-folder: sindy, subspace, behavioral, ...),
# so that each has its own ctest label and touching one module's headers rebuilds only its own tests.
# A new module adds a folder; no list here changes.
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(module IN LISTS children)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(sources)
    ctrlkit_add_test_suite(${module} SOURCES ${sources})
  endif()
endforeach()
