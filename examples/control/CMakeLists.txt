ctrlkit_add_example(biped_fl SOURCES biped_fl.cpp SIMULATION DEMO ARGS --repeats 3 --no-plot)
ctrlkit_add_example(quickstart SOURCES quickstart.cpp SIMULATION)
ctrlkit_add_example(biped_pid SOURCES biped_pid.cpp SIMULATION ARGS --no-plot)
# The paper's run (d = 0.8 sin 2t: an explained finite escape at t = 4.013 s), and the threshold
# amplitude with its bracketing runs just below (reaches tf) and just above (escapes) it.
ctrlkit_add_example(atan_tracking SOURCES atan_tracking.cpp SIMULATION ARGS --no-plot)
if(TARGET atan_tracking)
  add_test(NAME example.atan_tracking_threshold COMMAND atan_tracking --no-plot --find-max-amplitude
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example.atan_tracking_threshold PROPERTIES LABELS example)
endif()
