# Every *_test.cpp under this folder joins the module's one test executable.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
ctrlkit_add_test_suite(core SOURCES ${sources})
target_compile_definitions(ctrlkit_core_tests PRIVATE CTRLKIT_PROJECT_VERSION="${PROJECT_VERSION}")
