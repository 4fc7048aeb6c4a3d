ctrlkit_add_example(identify_dryer SOURCES identify_dryer.cpp ARGS --no-plot)
ctrlkit_add_example(identify_sys4 SOURCES identify_sys4.cpp ARGS --no-plot)
# Identification examples.
ctrlkit_add_example(lorenz_sindy SOURCES lorenz_sindy.cpp SIMULATION ARGS --no-plot)
if(TARGET lorenz_sindy)
  # Issue 6: the support must stay Lorenz's at 1 % noise (smoothed differences); a bad option must fail.
  add_test(NAME example.lorenz_sindy_noise COMMAND lorenz_sindy --noise 0.01 --no-plot
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME example.lorenz_sindy_bad_option COMMAND lorenz_sindy --no-such-option)
  set_tests_properties(example.lorenz_sindy_bad_option PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(example.lorenz_sindy_noise example.lorenz_sindy_bad_option PROPERTIES LABELS example)
endif()
if(TARGET identify_sys4)
  # Plots on, into a folder named in shell and gnuplot syntax: gnuplot runs without a shell and the
  # name reaches it as a quoted string, so it is written literally and nothing runs.
  add_test(NAME example.identify_sys4_literal_out_dir
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:identify_sys4> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/literal_out_dir
                   -DPNG=sys4_output.png -P ${PROJECT_SOURCE_DIR}/examples/no_shell_check.cmake)
  set_tests_properties(example.identify_sys4_literal_out_dir PROPERTIES LABELS example)
endif()
