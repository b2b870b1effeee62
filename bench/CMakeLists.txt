# Benchmarks: each prints its figures; none runs under ctest.
file(GLOB dihedra_bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${dihedra_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dihedra::apps dihedra::format dihedra_test_support dihedra_thread_defaults fmt::fmt)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
# flatten_scaling meshes balls of any size with TetGen (AGPL-3.0, fenced target).
if(TARGET dihedra_tetrahedralize AND TARGET flatten_scaling)
  target_link_libraries(flatten_scaling PRIVATE dihedra::tetrahedralize)
endif()
# polycube tetrahedralizes the surfaces of ../shared/data and spheres of any size (issue 7).
if(TARGET dihedra_tetrahedralize AND TARGET polycube)
  target_link_libraries(polycube PRIVATE dihedra::tetrahedralize)
endif()
