dihedra_add_module(flatten
  SOURCES src/flatten.cpp
  DEPS dihedra::angles)
