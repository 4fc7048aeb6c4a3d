ctrlkit_add_example(identify_dryer SOURCES identify_dryer.cpp ARGS --no-plot)
ctrlkit_add_example(identify_sys4 SOURCES identify_sys4.cpp ARGS --no-plot)
# Identification examples.
ctrlkit_add_example(lorenz_sindy SOURCES lorenz_sindy.cpp SIMULATION ARGS --no-plot)
