dihedra_add_module(reconstruct
  SOURCES src/reconstruct.cpp src/local_construction.cpp src/relations.cpp src/sparse_cholesky.cpp
          src/spectral.cpp src/greedy.cpp src/fixed.cpp src/similarity.cpp src/placement.cpp
  DEPS dihedra::flatten
  PRIVATE_DEPS dihedra::cholmod fmt::fmt)
