dihedra_add_module(core
  SOURCES src/tet_mesh.cpp src/file_io.cpp
  DEPS Eigen3::Eigen)
