# The reconstruction stage: internals (local constructions, CHOLMOD wrapper, affine removal,
# similarity) through the module's private headers, then the public reconstruct() and the tool.
dihedra_add_test(unit_reconstruct
  SOURCES local_construction_test.cpp solver_test.cpp reconstruct_test.cpp angles2mesh_test.cpp similarity_placement_test.cpp
  DEPS dihedra::reconstruct dihedra::format)
target_include_directories(test_unit_reconstruct PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../modules/reconstruct/src)
if(TARGET angles2mesh)
  add_dependencies(test_unit_reconstruct angles2mesh)
endif()
