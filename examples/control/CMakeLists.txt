ctrlkit_add_example(biped_fl SOURCES biped_fl.cpp SIMULATION DEMO ARGS --repeats 3 --no-plot)
ctrlkit_add_example(quickstart SOURCES quickstart.cpp SIMULATION)
