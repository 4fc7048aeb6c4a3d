ctrlkit_add_example(biped_fl SOURCES biped_fl.cpp SIMULATION DEMO ARGS --repeats 3 --no-plot)
ctrlkit_add_example(quickstart SOURCES quickstart.cpp SIMULATION)
ctrlkit_add_example(biped_pid SOURCES biped_pid.cpp SIMULATION ARGS --no-plot)
ctrlkit_add_example(atan_tracking SOURCES atan_tracking.cpp SIMULATION ARGS --no-plot)
