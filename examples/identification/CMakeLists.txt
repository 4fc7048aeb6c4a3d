# Identification examples.
ctrlkit_add_example(lorenz_sindy SOURCES lorenz_sindy.cpp
                    ARGS --data ${PROJECT_SOURCE_DIR}/tests/data/sindy/lorenz_N10000.csv)
