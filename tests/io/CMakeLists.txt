# Every *_test.cpp under this folder joins the module's one test executable.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(io SOURCES ${sources})
  target_compile_definitions(ctrlkit_io_tests PRIVATE CTRLKIT_IO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
