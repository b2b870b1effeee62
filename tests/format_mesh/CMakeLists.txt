dihedra_add_test(format_mesh
  SOURCES roundtrip_test.cpp reader_test.cpp malformed_test.cpp shared_data_test.cpp glb_test.cpp tlc_test.cpp
  DEPS dihedra::format dihedra_tinygltf)
