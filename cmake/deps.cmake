# Every dependency comes from a Debian package (scripts/setup.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)            # crc32 for the angle-field chunk checksums
find_package(OpenMP)

# CHOLMOD (SuiteSparse 5.x on Debian 12 ships no CMake config): plain find.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(dihedra_cholmod INTERFACE)
add_library(dihedra::cholmod ALIAS dihedra_cholmod)
target_include_directories(dihedra_cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(dihedra_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})

# tinygltf (header-only on Debian; its JSON is nlohmann's).
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
add_library(dihedra_tinygltf INTERFACE)
target_include_directories(dihedra_tinygltf INTERFACE ${TINYGLTF_INCLUDE_DIR})

# CLI11 and doctest: header-only.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_library(dihedra_cli11 INTERFACE)
target_include_directories(dihedra_cli11 INTERFACE ${CLI11_INCLUDE_DIR})
find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)

# TetGen (AGPL-3.0) is fenced in its own optional target (libigl's copyleft/ pattern).
if(DIHEDRA_WITH_TETGEN)
  find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
  find_library(TETGEN_LIBRARY tet REQUIRED)
  add_library(dihedra_libtet INTERFACE)
  target_include_directories(dihedra_libtet INTERFACE ${TETGEN_INCLUDE_DIR})
  target_link_libraries(dihedra_libtet INTERFACE ${TETGEN_LIBRARY})
  target_compile_definitions(dihedra_libtet INTERFACE TETLIBRARY)
endif()

# Real meshes for dataset tests; absent on a machine without ../shared.
set(DIHEDRA_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of real meshes (may be absent)")
