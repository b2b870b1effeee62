dihedra_add_module(flatten
  SOURCES src/flatten.cpp src/problem.cpp src/energy.cpp src/lbfgs.cpp src/tet_geometry.cpp
          src/spaces.cpp src/gauss_newton.cpp src/cholesky.cpp src/pcg.cpp src/untangle.cpp src/repair.cpp
  DEPS dihedra::angles
  PRIVATE_DEPS dihedra::cholmod fmt::fmt)
if(OpenMP_CXX_FOUND)
  target_link_libraries(dihedra_flatten PRIVATE OpenMP::OpenMP_CXX)
endif()
