ctrlkit_add_example(design_report SOURCES design_report.cpp SIMULATION ARGS --model biped --tf 2 --no-plot)
