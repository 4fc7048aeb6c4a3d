# The one-call user programs of the compile-cost check (docs/performance.md, "Compile cost"), built with
# CTRLKIT_EXAMPLE_COMPILE_COST: compiled at -O2 through the measuring launcher, and each run as the test
# compile_cost.<program>, which checks its one call against an independent reference.
# tests/compile_cost/check.sh --from <build> then reads the figures instead of compiling them again.
file(GLOB programs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS programs)
  get_filename_component(program ${source} NAME_WE)
  file(STRINGS ${source} simulation_include REGEX "#include <ctrlkit/simulation")
  set(lib ctrlkit::ctrlkit)
  if(simulation_include)
    if(NOT TARGET ctrlkit::simulation)
      message(STATUS "ctrlkit: compile-cost program '${program}' needs SUNDIALS; skipped")
      continue()
    endif()
    set(lib ctrlkit::simulation)
  endif()
  set(exe compile_cost_${program})
  add_executable(${exe} ${source})
  target_link_libraries(${exe} PRIVATE ${lib})
  target_compile_options(${exe} PRIVATE ${CTRLKIT_WARNINGS})
  ctrlkit_measure_compile_cost(${exe})
  add_test(NAME compile_cost.${program} COMMAND ${exe})
  set_tests_properties(compile_cost.${program} PROPERTIES LABELS compile_cost FAIL_REGULAR_EXPRESSION "FAILED")
endforeach()
