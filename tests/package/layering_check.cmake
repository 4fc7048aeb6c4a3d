# Run with -DINCLUDE=<folder holding ctrlkit/>: fails, naming the header and the include, when a header
# includes a module that its layer may not use (docs/architecture.md, "Layering"). A module is a folder
# of include/ctrlkit/, or a sub-folder of identification/; the top-level umbrella headers
# (ctrlkit/<name>.hpp) are exempt, since gathering modules is their purpose.

cmake_minimum_required(VERSION 3.25)

# module -> the modules its headers may include (itself always).
set(allowed_core "")
set(allowed_autodiff core)
set(allowed_models core autodiff)
set(allowed_analysis core autodiff models)
set(allowed_lti core)
set(allowed_io core)
set(allowed_optimization core)
set(allowed_identification/sindy core)
set(allowed_identification/subspace core io lti)
set(allowed_identification/behavioral core lti identification/subspace)
set(allowed_identification/pde core identification/sindy)
set(allowed_control core autodiff models analysis lti optimization identification/behavioral
                    identification/subspace)
set(allowed_simulation core autodiff models lti identification/sindy)

function(module_of path out)  # ctrlkit/<m>/... -> <m>, ctrlkit/identification/<s>/... -> identification/<s>
  if(path MATCHES "^ctrlkit/identification/([a-z_]+)/")
    set(${out} identification/${CMAKE_MATCH_1} PARENT_SCOPE)
  elseif(path MATCHES "^ctrlkit/([a-z_]+)/")
    set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
  else()
    set(${out} "" PARENT_SCOPE)  # an umbrella header, or a file not in a module folder
  endif()
endfunction()

get_filename_component(INCLUDE "${INCLUDE}" ABSOLUTE)
file(GLOB_RECURSE headers RELATIVE ${INCLUDE} ${INCLUDE}/ctrlkit/*.hpp)
list(SORT headers)
set(violations "")
foreach(header IN LISTS headers)
  module_of(${header} from)
  if(from STREQUAL "" OR from STREQUAL "identification")
    continue()  # umbrella headers (ctrlkit/identification/sindy.hpp and the like included)
  endif()
  if(NOT DEFINED allowed_${from})
    list(APPEND violations "${header}: module '${from}' has no layer (add it to tests/package/layering_check.cmake)")
    continue()
  endif()
  file(STRINGS ${INCLUDE}/${header} includes REGEX "^[ \t]*#[ \t]*include[ \t]*<ctrlkit/")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*<([^>]+)>.*" "\\1" target "${line}")
    module_of(${target} to)
    if(to STREQUAL "")
      if(NOT target STREQUAL "ctrlkit/version.hpp")
        list(APPEND violations "${header}: includes the umbrella header <${target}>; include the module's headers")
      endif()
    elseif(NOT to STREQUAL from AND NOT to IN_LIST allowed_${from})
      list(APPEND violations "${header}: includes <${target}>, but '${from}' may include only: ${allowed_${from}}")
    endif()
  endforeach()
endforeach()

list(LENGTH headers count)
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "ctrlkit layering broken:\n  ${text}")
endif()
message(STATUS "ctrlkit layering: ${count} headers, every include within its layer")
