# Every *_test.cpp under this folder joins the simulation test executable (needs SUNDIALS).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(simulation SOURCES ${sources} SIMULATION)
endif()
