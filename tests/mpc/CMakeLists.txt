# Every *_test.cpp under this folder joins the MPC test executable.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(mpc SOURCES ${sources})
endif()
# linear_mpc_test.cpp forbids Eigen heap allocations inside LinearMpc::step; the check must be compiled
# into every unit of the suite so that all Eigen code agrees on it.
if(TARGET ctrlkit_mpc_tests)
  target_compile_definitions(ctrlkit_mpc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
endif()
