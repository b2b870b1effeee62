dihedra_add_module(apps
  SOURCES src/apps.cpp
  DEPS dihedra::reconstruct)
