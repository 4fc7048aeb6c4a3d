# Every *_test.cpp under this folder joins the simulation test executable (needs SUNDIALS). The biped's
# closed loops (the heaviest instantiations, shared by their two files) form a second unity unit, so
# that the suite compiles as two units in parallel instead of one long tail of the build.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  ctrlkit_add_test_suite(simulation SOURCES ${sources} SIMULATION
                         SECOND_UNIT ${CMAKE_CURRENT_SOURCE_DIR}/biped_closed_loop_test.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/certificate_simulation_test.cpp)
endif()
