# Polycube maps (Sec. 5.1): generated balls and a handcrafted case to cubes, label side files,
# split corrections, an interior singularity chain, genus-0 surfaces of ../shared/data.
dihedra_add_test(unit_polycube SOURCES polycube_test.cpp DEPS dihedra::apps dihedra::flatten dihedra::reconstruct dihedra::angles dihedra::format)
target_include_directories(test_unit_polycube PRIVATE ${PROJECT_SOURCE_DIR}/modules/apps/src)  # polycube_checks.hpp
if(DIHEDRA_WITH_TETGEN)
  target_link_libraries(test_unit_polycube PRIVATE dihedra::tetrahedralize)
  target_compile_definitions(test_unit_polycube PRIVATE DIHEDRA_WITH_TETGEN=1)
endif()
