# Unit tests of dihedra::flatten. The solver pieces (L-BFGS, tet geometry, energy, reduced
# spaces) are private headers of the module, included from modules/flatten/src.
dihedra_add_test(unit_flatten
  SOURCES lbfgs_test.cpp tet_geometry_test.cpp energy_test.cpp pcg_test.cpp untangle_test.cpp flatten_test.cpp flatten_test_util.cpp
  DEPS dihedra::flatten dihedra::angles)
target_include_directories(test_unit_flatten PRIVATE ${PROJECT_SOURCE_DIR}/modules/flatten/src)

# Flatten then reconstruct (in process and through the tools), on generated meshes and, when
# present, the small meshes of ../shared/data.
dihedra_add_test(pipeline_flatten
  SOURCES pipeline_test.cpp flatten_test_util.cpp
  DEPS dihedra::flatten dihedra::reconstruct dihedra::apps dihedra::format)
