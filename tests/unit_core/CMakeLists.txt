dihedra_add_test(unit_core SOURCES local_edges_test.cpp tet_mesh_test.cpp file_io_test.cpp DEPS dihedra::core)
