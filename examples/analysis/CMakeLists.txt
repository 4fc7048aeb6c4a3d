# design_report is split in a report half (design_report.cpp, no model) and one model half per model,
# so that no translation unit instantiates all three models (design_report.hpp).
ctrlkit_add_example(design_report
  SOURCES design_report.cpp design_report_biped.cpp design_report_atan.cpp design_report_flexible.cpp
  SIMULATION ARGS --model biped --tf 2 --no-plot)
ctrlkit_example_contract_test(design_report ARGS --tf 2
                              FILES design_report_biped.csv PNGS design_report_biped.png
                              BAD --eps 0 | --eps nan | --tf -1 | --model cart | --reading paper
                                  | --alpha 1,x | --alpha 1,-1 | --alpha 1,2,3 | --model flexible --alpha 1,1,1,1
                                  | --model atan --reference 0.5 | --box=0 | --no-such-option)
