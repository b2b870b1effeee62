# libFuzzer targets, one per reader (issue 10): fuzz_<name> for every name of
# fuzz_readers.hpp, and make_corpus (the seed corpus). Configured by DIHEDRA_FUZZ=ON with clang;
# scripts/fuzz.sh builds and runs them.
set(dihedra_apps_src ${PROJECT_SOURCE_DIR}/modules/apps/src)
# The readers plus the .dafq decoder of apps, without the rest of apps
# (flatten, reconstruct and CHOLMOD are not needed to read a file).
add_library(dihedra_fuzz_readers STATIC fuzz_readers.cpp
  ${dihedra_apps_src}/quantize.cpp ${dihedra_apps_src}/quantize_indices.cpp ${dihedra_apps_src}/quantize_connectivity.cpp
  ${dihedra_apps_src}/quantize_range_coder.cpp ${dihedra_apps_src}/quantize_shaping.cpp)
target_include_directories(dihedra_fuzz_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/formats/src
                           ${PROJECT_SOURCE_DIR}/modules/apps/include PRIVATE ${dihedra_apps_src})
target_link_libraries(dihedra_fuzz_readers PUBLIC dihedra::format dihedra::angles fmt::fmt)

set(dihedra_fuzz_targets angle_field daf_hexdump medit gmsh vtk tlc tetgen obj off stl compressed_field prescriptions polycube_labels)
set(index 0)
foreach(name ${dihedra_fuzz_targets})
  add_executable(fuzz_${name} fuzz_main.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE DIHEDRA_FUZZ_TARGET=${index})
  target_link_libraries(fuzz_${name} PRIVATE dihedra_fuzz_readers)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  math(EXPR index "${index} + 1")
endforeach()
add_executable(make_corpus make_corpus.cpp)
target_link_libraries(make_corpus PRIVATE dihedra_fuzz_readers)
set_target_properties(make_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
list(TRANSFORM dihedra_fuzz_targets PREPEND fuzz_ OUTPUT_VARIABLE dihedra_fuzz_executables)
add_custom_target(fuzzers DEPENDS ${dihedra_fuzz_executables} make_corpus)
