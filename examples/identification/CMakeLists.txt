# identify_dryer reads DaISy's dryer.dat from CTRLKIT_DATA_DIR: without it the program exits with 77
# and its tests are SKIPPED. identify_sys4 makes its own records.
# Their driver (identify_common.hpp) is compiled once, into a library both link.
add_library(ctrlkit_identify_driver STATIC identify_driver.cpp)
target_link_libraries(ctrlkit_identify_driver PUBLIC ctrlkit_example_toolkit)
target_include_directories(ctrlkit_identify_driver PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(ctrlkit_identify_driver PRIVATE CTRLKIT_DATA_DIR="${CTRLKIT_DATA_DIR}")
target_compile_options(ctrlkit_identify_driver PRIVATE ${CTRLKIT_WARNINGS})
if(CTRLKIT_EXAMPLE_COMPILE_COST)  # as ctrlkit_add_example does for the programs
  ctrlkit_measure_compile_cost(ctrlkit_identify_driver)
endif()
ctrlkit_add_example(identify_dryer SOURCES identify_dryer.cpp ARGS --no-plot)
ctrlkit_add_example(identify_sys4 SOURCES identify_sys4.cpp ARGS --no-plot)
foreach(program identify_dryer identify_sys4)
  if(TARGET ${program})
    target_link_libraries(${program} PRIVATE ctrlkit_identify_driver)
  endif()
endforeach()
if(TARGET identify_dryer)
  set_tests_properties(example.identify_dryer PROPERTIES SKIP_RETURN_CODE 77)
endif()
# Bad values and records: options, the column split, a strict reader's refusals (tests/io/data).
set(io_data ${PROJECT_SOURCE_DIR}/tests/io/data)
ctrlkit_example_contract_test(identify_dryer
                              FILES dryer_output.csv dryer_singular_values.csv
                              PNGS dryer_output.png dryer_singular_values.png
                              BAD --order -1 | --order 2.5 | --block-rows 0 | --method pem | --inputs 0
                                  | --inputs 2 | --outputs 2 | --ts 0 | --ts nan | --plot-samples -1
                                  | --data ${io_data}/text_cell.csv | --data ${io_data}/no_such_file.csv
                                  | --no-such-option)
ctrlkit_example_contract_test(identify_sys4
                              FILES sys4_output.csv sys4_singular_values.csv
                              PNGS sys4_output.png sys4_singular_values.png
                              BAD --order=x | --block-rows=1e30 | --outputs 3 | --inputs 5
                                  | --validation ${io_data}/empty_cell.csv | --method=MOESP)
# Identification examples.
ctrlkit_add_example(lorenz_sindy SOURCES lorenz_sindy.cpp SIMULATION ARGS --no-plot)
if(TARGET lorenz_sindy)
  # Issue 6: the support must stay Lorenz's at 1 % noise (smoothed differences).
  add_test(NAME example.lorenz_sindy_noise COMMAND lorenz_sindy --noise 0.01 --no-plot
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example.lorenz_sindy_noise PROPERTIES LABELS example)
endif()
if(TARGET identify_sys4)
  # Plots on, into a folder named in shell and gnuplot syntax: gnuplot runs without a shell and the
  # name reaches it as a quoted string, so it is written literally and nothing runs.
  add_test(NAME example.identify_sys4_literal_out_dir
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:identify_sys4> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/literal_out_dir
                   -DPNG=sys4_output.png -P ${PROJECT_SOURCE_DIR}/examples/no_shell_check.cmake)
  set_tests_properties(example.identify_sys4_literal_out_dir PROPERTIES LABELS example)
endif()
if(TARGET lorenz_sindy)
  # The contract (docs/examples.md) with plots on, on the default data; the reference file read
  # strictly and checked as Lorenz; bad data files refused with exit 2 (tests/io/data).
  set(io_data ${PROJECT_SOURCE_DIR}/tests/io/data)
  ctrlkit_example_contract_test(lorenz_sindy FILES lorenz_sindy_trajectory.csv PNGS lorenz_sindy_trajectory.png
                                BAD --data ${io_data}/one_row.csv --states 1 | --data ${io_data}/empty_cell.csv
                                    | --data ${io_data}/text_cell.csv | --data ${io_data}/nan_row.csv
                                    | --data ${io_data}/header_unannounced.csv | --data ${io_data}/no_such_file.csv
                                    | --states 64 --degree 16 | --seed 1e30 | --seed -1 | --window 10
                                    | --degree 0)
  add_test(NAME example.lorenz_sindy_reference_file
           COMMAND lorenz_sindy --data ${PROJECT_SOURCE_DIR}/tests/data/sindy/lorenz_N10000.csv --lorenz --no-plot
                   --out ${CMAKE_CURRENT_BINARY_DIR}/lorenz_reference_file)
  set_tests_properties(example.lorenz_sindy_reference_file PROPERTIES LABELS example)
endif()
ctrlkit_add_example(sindy_fl SOURCES sindy_fl.cpp SIMULATION ARGS --no-plot)
ctrlkit_example_contract_test(sindy_fl FILES sindy_fl.csv PNGS sindy_fl.png
                              BAD --train 0 | --dt 1 | --threshold -1 | --amplitude nan)
# PDE-FIND on its own Burgers simulation (256 x 101; a second or so); the check: exactly the true terms.
ctrlkit_add_example(pde_find SOURCES pde_find.cpp ARGS --pde burgers --no-plot)
if(TARGET pde_find)
  set(io_data ${PROJECT_SOURCE_DIR}/tests/io/data)
  ctrlkit_example_contract_test(pde_find FILES pde_find_field.csv pde_find_residual.csv
                                PNGS pde_find_field.png pde_find_residual.png
                                BAD --pde heat | --noise -0.01 | --method lasso | --data ${io_data}/no_such_prefix
                                    | --seed -1
                                    | --pde kdv --data ${PROJECT_SOURCE_DIR}/tests/data/pdefind/kdv)
  # The paper's Burgers data (the block of tests/data/pdefind) at 1 % noise by the weak form: the true terms.
  add_test(NAME example.pde_find_burgers_weak_noise
           COMMAND pde_find --data ${PROJECT_SOURCE_DIR}/tests/data/pdefind/burgers --method weak
                   --noise 0.01 --no-plot --out ${CMAKE_CURRENT_BINARY_DIR}/pde_find_burgers_weak)
  set_tests_properties(example.pde_find_burgers_weak_noise PROPERTIES LABELS example)
  # The check itself: clean KdV with TrainSTRidge's default L0 weight finds u_t = 0, which it reports.
  add_test(NAME example.pde_find_check_fails
           COMMAND pde_find --pde kdv --l0-penalty -1 --no-plot --out ${CMAKE_CURRENT_BINARY_DIR}/pde_find_check_fails)
  set_tests_properties(example.pde_find_check_fails PROPERTIES LABELS example
                       PASS_REGULAR_EXPRESSION "sanity check failed: the identified PDE does not have the true terms")
endif()
