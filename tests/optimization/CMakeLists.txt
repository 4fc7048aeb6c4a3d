# Every *_test.cpp under this folder joins the module's one test executable.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(optimization SOURCES ${sources})
endif()
# qp_allocation_test.cpp forbids Eigen heap allocations in the receding-horizon loop; the check must
# be compiled into every unit of the suite (one unity unit) so that all Eigen code agrees on it.
if(TARGET ctrlkit_optimization_tests)
  target_compile_definitions(ctrlkit_optimization_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
endif()
