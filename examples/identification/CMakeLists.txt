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
