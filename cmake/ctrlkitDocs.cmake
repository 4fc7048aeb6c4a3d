# `docs` target: the API reference from the Doxygen comments, when Doxygen is installed.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME ctrlkit)
  set(DOXYGEN_PROJECT_NUMBER ${PROJECT_VERSION})
  set(DOXYGEN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/docs)
  set(DOXYGEN_EXTRACT_ALL NO)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED YES)
  # Every public entity must be documented; a parameter list may stay partial where a summary says it all.
  set(DOXYGEN_WARN_IF_INCOMPLETE_DOC NO)
  set(DOXYGEN_WARN_AS_ERROR FAIL_ON_WARNINGS)
  set(DOXYGEN_EXCLUDE_PATTERNS "*/detail/*")
  set(DOXYGEN_EXCLUDE_SYMBOLS "ctrlkit::detail" "ctrlkit::*::detail" "Eigen")
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_QUIET YES)
  set(DOXYGEN_DISTRIBUTE_GROUP_DOC YES)
  set(DOXYGEN_ENABLE_PREPROCESSING YES)
  set(DOXYGEN_MACRO_EXPANSION NO)
  doxygen_add_docs(docs ${PROJECT_SOURCE_DIR}/include
                   COMMENT "Building the ctrlkit API reference")
else()
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E echo
                    "ctrlkit: Doxygen not found (Debian: apt-get install doxygen); API reference skipped")
endif()
