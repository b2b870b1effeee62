# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.20)
project(dihedra VERSION 0.1.0 LANGUAGES CXX)

set(DIHEDRA_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DIHEDRA_TOP_LEVEL ON)
endif()
option(DIHEDRA_BUILD_TESTS "Build the doctest suite" ${DIHEDRA_TOP_LEVEL})
option(DIHEDRA_BUILD_TOOLS "Build the staged executables" ${DIHEDRA_TOP_LEVEL})
option(DIHEDRA_BUILD_BENCH "Build the benchmarks in bench/" ${DIHEDRA_TOP_LEVEL})
option(DIHEDRA_WITH_TETGEN "Tetrahedralize surfaces with TetGen (AGPL-3.0)" ON)
option(DIHEDRA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DIHEDRA_FUZZ "libFuzzer targets of the readers in fuzz/ (clang only; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(dihedra_helpers)
include(deps)

# Placement coding (.dafq 2.0) has the encoder run the decoder's arithmetic to choose its
# indices, so every build must round alike: no fused multiply-adds contracted by one compiler
# or target and not by another.
add_compile_options(-ffp-contract=off)
if(DIHEDRA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DIHEDRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DIHEDRA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer and the sanitizers in every library; fuzz/ links -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(modules/core)
add_subdirectory(formats)
add_subdirectory(modules/angles)
add_subdirectory(modules/flatten)
add_subdirectory(modules/reconstruct)
add_subdirectory(modules/apps)
# Linked into every executable (tools, tests, benches): one OpenBLAS thread by default
# (tools/common/thread_defaults.cpp).
add_library(dihedra_thread_defaults OBJECT tools/common/thread_defaults.cpp)
if(DIHEDRA_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(DIHEDRA_BUILD_TESTS OR DIHEDRA_BUILD_BENCH)
  # Generated meshes and data lookup, shared by tests and benchmarks.
  add_library(dihedra_test_support STATIC tests/support/test_support.cpp)
  target_include_directories(dihedra_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
  target_link_libraries(dihedra_test_support PUBLIC dihedra::core)
endif()
if(DIHEDRA_BUILD_TESTS)
  enable_testing()
  # What ctest needs and nothing more (no benchmarks): `make -f Makefile.pipeline test` builds
  # this target; every test executable and, with the tools, the tools join it.
  add_custom_target(dihedra_check)
  if(DIHEDRA_BUILD_TOOLS)
    add_dependencies(dihedra_check mesh2angles angles-edit angles-flatten angles2mesh angles-quantize mesh-generate)
  endif()
  add_subdirectory(tests)
endif()
if(DIHEDRA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DIHEDRA_FUZZ)
  add_subdirectory(fuzz)
endif()
