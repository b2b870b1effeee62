dihedra_add_module(format
  SOURCES src/angle_field.cpp src/mesh_io.cpp src/medit.cpp src/gmsh.cpp src/vtk.cpp src/tlc.cpp
          src/tetgen_files.cpp src/surface_io.cpp src/gltf.cpp src/prescription_text.cpp
          src/compressed_field.cpp src/polycube_labels.cpp
  DEPS dihedra::core
  PRIVATE_DEPS fmt::fmt ZLIB::ZLIB dihedra_tinygltf)
