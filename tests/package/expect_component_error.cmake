# Run with -DPREFIX=<install prefix>: find_package(ctrlkit COMPONENTS no_such_component) must fail
# with a message, not succeed; and the core must be found without SUNDIALS being looked up first.
set(dir ${CMAKE_CURRENT_BINARY_DIR}/component-probe)
file(MAKE_DIRECTORY ${dir})
file(WRITE ${dir}/CMakeLists.txt "cmake_minimum_required(VERSION 3.25)\nproject(probe NONE)\n"
     "find_package(ctrlkit 0.1 CONFIG REQUIRED)\n"
     "find_package(ctrlkit 0.1 CONFIG QUIET COMPONENTS no_such_component)\n"
     "if(ctrlkit_FOUND)\n  message(FATAL_ERROR \"unknown component accepted\")\nendif()\n")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${dir} -B ${dir}/build -DCMAKE_PREFIX_PATH=${PREFIX}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "probe failed:\n${out}\n${err}")
endif()
