# Runs an example with plots on and --out set to a folder whose name is written in shell and gnuplot
# syntax: the example must succeed, write its PNG into that folder (when gnuplot is installed), and
# nothing that the name spells may run. Arguments: -DEXE=<example> -DWORK=<scratch folder> -DPNG=<file>.
file(REMOVE_RECURSE "${WORK}")
set(dir [=[out $(touch shell_ran) `touch backtick_ran`; "dq" q'; system("touch gnuplot_ran"); a='x]=])
file(MAKE_DIRECTORY "${WORK}/${dir}")
execute_process(COMMAND "${EXE}" --out "${WORK}/${dir}" WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --out '${dir}' exited with ${rc}")
endif()
foreach(marker shell_ran backtick_ran gnuplot_ran)  # each would be created in the working folder
  if(EXISTS "${WORK}/${marker}")
    message(FATAL_ERROR "the folder name was executed: ${WORK}/${marker} exists")
  endif()
endforeach()
find_program(GNUPLOT gnuplot)
if(GNUPLOT AND NOT EXISTS "${WORK}/${dir}/${PNG}")
  message(FATAL_ERROR "gnuplot is installed but ${PNG} was not written into '${dir}'")
endif()
