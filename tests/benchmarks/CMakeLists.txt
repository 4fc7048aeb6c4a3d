# Google Benchmark programs, one per <module>_bench.cpp; those named *_cvode_bench.cpp need SUNDIALS.
# Time them from a `release` build (see docs/performance.md). Each also runs once as a ctest case
# (`benchmark.<name>`, label `benchmark`): one iteration per benchmark, so that the result checks every
# program makes (exit status 1 on a wrong result) fail `ctest --preset release`, not only a manual run.
find_package(benchmark CONFIG REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source IN LISTS sources)
  get_filename_component(name ${source} NAME_WE)
  if(name MATCHES "_cvode_bench$")
    ctrlkit_add_benchmark(${name} SOURCES ${source} SIMULATION)
  else()
    ctrlkit_add_benchmark(${name} SOURCES ${source})
  endif()
  if(TARGET ${name})
    set(filter "")
    if(name STREQUAL "subspace_bench")
      set(filter "--benchmark_filter=-/100000")  # the 1e5-sample cases need CTRLKIT_SYS4_EST
    endif()
    add_test(NAME benchmark.${name} COMMAND ${name} --benchmark_min_time=0 ${filter})
    set_tests_properties(benchmark.${name} PROPERTIES LABELS benchmark)
  endif()
endforeach()
