# Every *_test.cpp under this folder joins the receding-horizon test executable (needs SUNDIALS).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(receding_horizon SOURCES ${sources} SIMULATION)
endif()
