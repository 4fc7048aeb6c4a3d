ctrlkit_add_example(lie_flexible_joint SOURCES lie_flexible_joint.cpp)
ctrlkit_example_contract_test(lie_flexible_joint FILES lie_flexible_joint.csv
                              BAD --state 1,2,3 | --state 1,2,3,x | --state 1e4,0,0,0 | --out)
