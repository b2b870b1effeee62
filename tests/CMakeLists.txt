# The test sources only drive the modules and tools, which keep the build type's optimization
# (-O3 in Release). Compiling the tests themselves lower cuts their compile time by a third (the
# sanitizer build, at -O0, by more), and they are half of CI's build.
set(DIHEDRA_TEST_OPTIMIZATION "-O1" CACHE STRING
  "Optimization flag for the test sources alone; the modules and tools keep the build type's")
if(DIHEDRA_TEST_OPTIMIZATION)
  add_compile_options(${DIHEDRA_TEST_OPTIMIZATION})
endif()

add_library(dihedra_test_main STATIC main.cpp)
target_include_directories(dihedra_test_main PUBLIC ${DOCTEST_INCLUDE_DIR})
target_link_libraries(dihedra_test_main PUBLIC dihedra_test_support)
target_compile_definitions(dihedra_test_main PUBLIC DOCTEST_CONFIG_NO_COMPARISON_WARNING_SUPPRESSION)

# Each folder below owns its CMakeLists.txt (unit/<module>, format, pipeline, dataset).
file(GLOB dihedra_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${dihedra_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
