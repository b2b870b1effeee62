dihedra_add_module(apps
  SOURCES src/edit.cpp src/optimize.cpp
  DEPS dihedra::reconstruct)
