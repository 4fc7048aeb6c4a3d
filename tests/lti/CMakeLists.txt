# The module's tests in two executables, so that each unity unit stays within the compile budget of a
# suite (docs/contributing.md, "Build cost"): ctrlkit_lti_realization_io_tests holds the realization
# tests (Kalman decomposition, ERA, eigenvalue checks) and the model file tests, ctrlkit_lti_tests every
# other *_test.cpp of this folder. `ctest -L lti` runs both (-L is a regular expression).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(second ${CMAKE_CURRENT_SOURCE_DIR}/realization_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/model_io_test.cpp)
list(REMOVE_ITEM sources ${second})
if(sources)
  ctrlkit_add_test_suite(lti SOURCES ${sources})
endif()
ctrlkit_add_test_suite(lti_realization_io SOURCES ${second})
