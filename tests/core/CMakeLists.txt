ctrlkit_add_test_suite(core SOURCES dual_test.cpp assert_test.cpp version_test.cpp)
target_compile_definitions(ctrlkit_core_tests PRIVATE
  CTRLKIT_PROJECT_VERSION="${PROJECT_VERSION}")
