# One folder per module; each examples/<module>/CMakeLists.txt calls ctrlkit_add_example.

# The examples' toolkit (examples/common, docs/examples.md): CLI11, nlohmann/json and fmt, for the
# examples only; ctrlkit::ctrlkit stays Eigen-only.
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 CONFIG QUIET)
find_package(fmt CONFIG QUIET)
if(NOT CLI11_FOUND OR NOT nlohmann_json_FOUND OR NOT fmt_FOUND)
  message(FATAL_ERROR "ctrlkit: the examples need CLI11, nlohmann/json and fmt "
                      "(Debian: apt-get install libcli11-dev nlohmann-json3-dev libfmt-dev); "
                      "or configure with -DCTRLKIT_BUILD_EXAMPLES=OFF")
endif()
# CLI11 and nlohmann/json are compiled once, in common/cli.cpp and common/json.cpp; the headers need
# only fmt.
add_library(ctrlkit_example_toolkit STATIC common/cli.cpp common/json.cpp)
target_link_libraries(ctrlkit_example_toolkit PUBLIC ctrlkit::ctrlkit fmt::fmt
                                              PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(ctrlkit_example_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ctrlkit_example_toolkit PRIVATE ${CTRLKIT_WARNINGS})

# ctrlkit_example_contract_test(<name> [PNGS <png...>] [FILES <file...>] [ARGS <args...>] [BAD <args...>])
# The contract of docs/examples.md, tested on one example with plots on:
#   example.<name>.plots       --out into a new folder: exit 0, FILES and PNGS there, each PNG a valid
#                              image (PNG signature, IHDR width and height > 0); gnuplot is required
#   example.<name>.unwritable  --out where no folder can be made: exit 2 and no file anywhere
#   example.<name>.bad_value   each BAD argument list (lists separated by a "|" item): exit 2
#   example.<name>.json        --json: stdout is one JSON object (with --no-plot)
# ARGS are passed to every run (e.g. to keep it short). An example that exits with 77 (example::
# exit_skipped: third-party data it needs is absent) makes each of these tests SKIPPED; give the
# example's own test (ctrlkit_add_example) SKIP_RETURN_CODE 77 for the same.
function(ctrlkit_example_contract_test name)
  if(NOT TARGET ${name})
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "PNGS;FILES;ARGS;BAD" ${ARGN})
  set(script ${PROJECT_SOURCE_DIR}/examples/contract_check.cmake)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/contract/${name})
  # Lists reach the script joined by "^" (arguments) and "|" (argument lists of BAD).
  list(JOIN ARG_ARGS "^" args)
  list(JOIN ARG_BAD "^" bad)
  list(JOIN ARG_PNGS "^" pngs)
  list(JOIN ARG_FILES "^" files)
  foreach(mode plots unwritable bad_value json)
    if(mode STREQUAL "bad_value" AND NOT ARG_BAD)
      continue()
    endif()
    add_test(NAME example.${name}.${mode}
             COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DEXE=$<TARGET_FILE:${name}> -DWORK=${work}/${mode}
                     "-DARGS=${args}" "-DBAD=${bad}" "-DPNGS=${pngs}" "-DFILES=${files}" -P ${script})
    set_tests_properties(example.${name}.${mode} PROPERTIES LABELS example
                         SKIP_REGULAR_EXPRESSION "ctrlkit example skipped")
  endforeach()
endfunction()

ctrlkit_add_module_folders()

# Every example links the toolkit (the folders' own CMakeLists call ctrlkit_add_example).
get_property(folders DIRECTORY PROPERTY SUBDIRECTORIES)
foreach(folder IN LISTS folders)
  get_property(targets DIRECTORY ${folder} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE" AND NOT target STREQUAL "ctrlkit_example_toolkit")
      target_link_libraries(${target} PRIVATE ctrlkit_example_toolkit)
    endif()
  endforeach()
endforeach()
