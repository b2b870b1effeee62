# Numerical faults through the executables (issue 10): degenerate and near-degenerate tets,
# angles at the bounds, a 1-tet mesh, flattening that cannot converge; never a NaN in an output.
dihedra_add_test(numerical_faults SOURCES numerical_faults_test.cpp DEPS dihedra::format)
target_include_directories(test_numerical_faults PRIVATE ${PROJECT_SOURCE_DIR}/tests/format_daf)
# The 1M-tet round trip: not in the default ctest run (minutes, GBs). Configure with
# -DDIHEDRA_LARGE_TESTS=ON, then `ctest -L large`.
option(DIHEDRA_LARGE_TESTS "Register the 1M-tet tests (label 'large')" OFF)
if(DIHEDRA_LARGE_TESTS)
  add_test(NAME numerical_faults_large COMMAND test_numerical_faults --no-skip -tc=*1M*)
  set_tests_properties(numerical_faults_large PROPERTIES
    ENVIRONMENT "DIHEDRA_BIN=${PROJECT_BINARY_DIR}/bin;DIHEDRA_SOURCE=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=PASSIVE"
    LABELS large TIMEOUT 3600)
endif()
