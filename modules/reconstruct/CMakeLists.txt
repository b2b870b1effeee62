dihedra_add_module(reconstruct
  SOURCES src/reconstruct.cpp
  DEPS dihedra::flatten
  PRIVATE_DEPS dihedra::cholmod)
