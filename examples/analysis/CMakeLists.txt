# design_report is split in a report half (design_report.cpp, no model) and one model half per model,
# so that no translation unit instantiates all three models (design_report.hpp).
ctrlkit_add_example(design_report
  SOURCES design_report.cpp design_report_biped.cpp design_report_atan.cpp design_report_flexible.cpp
  SIMULATION ARGS --model biped --tf 2 --no-plot)
