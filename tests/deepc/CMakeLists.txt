# Every *_test.cpp under this folder joins the DeePC suite (label deepc, one unity unit).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(deepc SOURCES ${sources})
endif()
# deepc_test.cpp forbids Eigen heap allocations in the closed loop; the check must be compiled into
# every unit of the suite so that all Eigen code agrees on it.
if(TARGET ctrlkit_deepc_tests)
  target_compile_definitions(ctrlkit_deepc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
endif()
