dihedra_add_module(apps
  SOURCES src/edit.cpp src/optimize.cpp src/interpolate.cpp src/generate.cpp src/polycube.cpp src/polycube_checks.cpp src/polycube_normals.cpp src/polycube_deformation.cpp src/polycube_sphere.cpp src/polycube_snap.cpp
          src/quantize.cpp src/quantize_indices.cpp src/quantize_connectivity.cpp src/quantize_range_coder.cpp src/quantize_shaping.cpp src/quantize_placement.cpp
  DEPS dihedra::reconstruct
  PRIVATE_DEPS dihedra::cholmod fmt::fmt)
