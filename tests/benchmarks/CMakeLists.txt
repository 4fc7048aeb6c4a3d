# Google Benchmark programs, one per <module>_bench.cpp; those named *_cvode_bench.cpp need SUNDIALS.
# They are never part of ctest: run them from a `release` build (see docs/performance.md).
find_package(benchmark CONFIG REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source IN LISTS sources)
  get_filename_component(name ${source} NAME_WE)
  if(name MATCHES "_cvode_bench$")
    ctrlkit_add_benchmark(${name} SOURCES ${source} SIMULATION)
  else()
    ctrlkit_add_benchmark(${name} SOURCES ${source})
  endif()
endforeach()
