dihedra_add_module(angles
  SOURCES src/topology.cpp src/dihedral.cpp src/constraints.cpp src/summary.cpp
  DEPS dihedra::core dihedra::format)
if(OpenMP_CXX_FOUND)
  target_link_libraries(dihedra_angles PUBLIC OpenMP::OpenMP_CXX)
endif()
# TetGen (AGPL-3.0) fenced in its own target: only mesh2angles links it.
if(DIHEDRA_WITH_TETGEN)
  dihedra_add_module(tetrahedralize
    SOURCES src/tetrahedralize.cpp
    DEPS dihedra::core
    PRIVATE_DEPS dihedra_libtet)
endif()
