# Helpers for ctrlkit's own tests, examples and benchmarks (warnings are PRIVATE to them).

set(CTRLKIT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
option(CTRLKIT_UNITY_TESTS "Compile each test suite as one translation unit (faster cold builds)" ON)
option(CTRLKIT_EXAMPLE_COMPILE_COST
       "Compile the examples and the one-call programs of tests/compile_cost at -O2, as a user would, and record each one's compile CPU time and memory" OFF)
# The compiler of a user's program. The examples and the compile-cost programs (when measured) and the
# package consumers are compiled with it, whichever compiler builds the unit tests: the dev preset builds
# the tests with clang, which compiles them 2-2.5x faster, and the compile-cost budgets are g++ figures
# (docs/contributing.md, "Build cost").
find_program(CTRLKIT_USER_CXX NAMES g++ DOC "Compiler of the example, compile-cost and package-consumer programs (default: g++)")
if(NOT CTRLKIT_USER_CXX)
  set(CTRLKIT_USER_CXX ${CMAKE_CXX_COMPILER} CACHE FILEPATH "" FORCE)
endif()
set(CTRLKIT_SANITIZE "" CACHE STRING
    "Sanitizers for the unit-test executables (-fsanitize=<list>, e.g. address,undefined; the dev preset sets it)")

# ctrlkit_add_test_suite(<module> SOURCES <files...> [SECOND_UNIT <files...>] [SIMULATION])
# One GoogleTest executable per module, ctrlkit_<module>_tests. SIMULATION links ctrlkit::simulation;
# such a suite is skipped (with a message) when SUNDIALS was not found. SECOND_UNIT names sources
# (also listed in SOURCES) that the unity build compiles as a second translation unit: for a suite
# whose single unit would be the tail of a parallel build.
function(ctrlkit_add_test_suite module)
  cmake_parse_arguments(ARG "SIMULATION" "" "SOURCES;SECOND_UNIT" ${ARGN})
  set(lib ctrlkit::ctrlkit)
  if(ARG_SIMULATION)
    if(NOT TARGET ctrlkit::simulation)
      message(STATUS "ctrlkit: test suite '${module}' needs SUNDIALS; skipped")
      return()
    endif()
    set(lib ctrlkit::simulation)
  endif()
  set(exe ctrlkit_${module}_tests)
  add_executable(${exe} ${ARG_SOURCES})
  # One translation unit per suite: the test files of a module call the same heavy functions
  # (identify_subspace, CVODE loops over AD types), and a unity build compiles each of them once
  # instead of once per file (docs/contributing.md, "Build cost").
  set_target_properties(${exe} PROPERTIES UNITY_BUILD ${CTRLKIT_UNITY_TESTS} UNITY_BUILD_BATCH_SIZE 0)
  if(ARG_SECOND_UNIT)
    set_target_properties(${exe} PROPERTIES UNITY_BUILD_MODE GROUP)
    set_source_files_properties(${ARG_SOURCES} PROPERTIES UNITY_GROUP first)
    set_source_files_properties(${ARG_SECOND_UNIT} PROPERTIES UNITY_GROUP second)
  endif()
  if(CTRLKIT_UNITY_TESTS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # The unity source includes the test files, so GCC takes them for headers and warns about their
    # fixtures in anonymous namespaces; that warning is about headers shared between files.
    target_compile_options(${exe} PRIVATE -Wno-subobject-linkage)
  endif()
  target_link_libraries(${exe} PRIVATE ${lib} GTest::gtest_main)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${exe} PRIVATE ${CTRLKIT_WARNINGS})
  if(CTRLKIT_SANITIZE)
    # The unit tests are built once, instrumented: a second, plain Debug build of the same tests would
    # double the build for little (docs/contributing.md, "Build cost"). Examples stay uninstrumented,
    # compiled as a user compiles them.
    target_compile_options(${exe} PRIVATE -fsanitize=${CTRLKIT_SANITIZE} -fno-sanitize-recover=all
                                          -fno-omit-frame-pointer)
    target_link_options(${exe} PRIVATE -fsanitize=${CTRLKIT_SANITIZE})
  endif()
  target_compile_definitions(${exe} PRIVATE CTRLKIT_DATA_DIR="${CTRLKIT_DATA_DIR}"
                                            CTRLKIT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

# ctrlkit_measure_compile_cost(<target>): compiles <target> at -O2 with the user's compiler
# (CTRLKIT_USER_CXX), as a user would, through a launcher that records each compile's CPU time and peak
# memory; tests/compile_cost/check.sh --from reads these figures instead of compiling the program a
# second time (docs/contributing.md, "Build cost").
function(ctrlkit_measure_compile_cost target)
  target_compile_options(${target} PRIVATE -O2)
  set_target_properties(
    ${target} PROPERTIES CXX_COMPILER_LAUNCHER
                         "${PROJECT_SOURCE_DIR}/tests/compile_cost/measure_compile.sh;--compiler;${CTRLKIT_USER_CXX}")
endfunction()

# ctrlkit_add_example(<name> SOURCES <files...> [SIMULATION] [DEMO] [ARGS <args...>])
# An example program, registered as the test example.<name> run with ARGS (it returns non-zero when
# its own sanity check fails). SIMULATION examples are built only when ctrlkit::simulation exists.
# DEMO marks the program that `cmake --workflow --preset demo` runs.
function(ctrlkit_add_example name)
  cmake_parse_arguments(ARG "SIMULATION;DEMO" "" "SOURCES;ARGS" ${ARGN})
  set(lib ctrlkit::ctrlkit)
  if(ARG_SIMULATION)
    if(NOT TARGET ctrlkit::simulation)
      message(STATUS "ctrlkit: example '${name}' needs SUNDIALS; skipped")
      return()
    endif()
    set(lib ctrlkit::simulation)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${lib})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  if(CTRLKIT_EXAMPLE_COMPILE_COST)
    ctrlkit_measure_compile_cost(${name})
  endif()
  target_compile_options(${name} PRIVATE ${CTRLKIT_WARNINGS})
  target_compile_definitions(${name} PRIVATE CTRLKIT_DATA_DIR="${CTRLKIT_DATA_DIR}"
                                             CTRLKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME example.${name} COMMAND ${name} ${ARG_ARGS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(labels example)
  if(ARG_DEMO)
    list(APPEND labels demo)
  endif()
  set_tests_properties(example.${name} PROPERTIES LABELS "${labels}")
endfunction()

# ctrlkit_add_benchmark(<name> SOURCES <files...> [SIMULATION]): a Google Benchmark program (tests/benchmarks adds its one-iteration ctest case).
function(ctrlkit_add_benchmark name)
  cmake_parse_arguments(ARG "SIMULATION" "" "SOURCES" ${ARGN})
  set(lib ctrlkit::ctrlkit)
  if(ARG_SIMULATION)
    if(NOT TARGET ctrlkit::simulation)
      return()
    endif()
    set(lib ctrlkit::simulation)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${lib} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${CTRLKIT_WARNINGS})
  target_compile_definitions(${name} PRIVATE CTRLKIT_DATA_DIR="${CTRLKIT_DATA_DIR}"
                                             CTRLKIT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endfunction()

# Every sub-folder with a CMakeLists.txt is a module: each module owns its folder, so modules never
# edit a shared list.
function(ctrlkit_add_module_folders)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
