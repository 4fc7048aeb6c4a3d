# Every *_test.cpp under this folder joins the module's one test executable.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(lti SOURCES ${sources})
endif()
