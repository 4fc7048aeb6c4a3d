# One test executable per identification module (sindy, subspace, behavioral), so that each has its
# own ctest label and touching one module's headers rebuilds only its own tests.
foreach(module IN ITEMS behavioral sindy subspace)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(sources)
    ctrlkit_add_test_suite(${module} SOURCES ${sources})
  endif()
endforeach()
