if(DIHEDRA_WITH_TETGEN)
  dihedra_add_test(unit_tetgen SOURCES tetrahedralize_test.cpp DEPS dihedra::tetrahedralize dihedra::format dihedra::angles)
endif()
