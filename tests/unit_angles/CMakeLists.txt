# Unit tests of dihedra::angles. The identity tests include the module's private formulas
# (modules/angles/src/tet_terms.hpp) so that the very code the constraints use is checked.
dihedra_add_test(unit_angles
  SOURCES topology_test.cpp identities_test.cpp dihedral_test.cpp constraints_test.cpp angles_test_util.cpp
  DEPS dihedra::angles)
target_include_directories(test_unit_angles PRIVATE ${PROJECT_SOURCE_DIR}/modules/angles/src)

# The same checks on every real mesh of ../shared/data (skipped when it is absent).
dihedra_add_test(dataset_angles
  SOURCES dataset_test.cpp angles_test_util.cpp
  DEPS dihedra::angles dihedra::format)
target_include_directories(test_dataset_angles PRIVATE ${PROJECT_SOURCE_DIR}/modules/angles/src)
