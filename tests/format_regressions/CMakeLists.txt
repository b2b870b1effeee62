# Inputs that once crashed or broke a reader (found by fuzz/, issue 10), replayed through the
# fuzz targets' own code: inputs/<target>/<file>, target as in fuzz/fuzz_readers.hpp.
dihedra_add_test(format_regressions
  SOURCES regressions_test.cpp ${PROJECT_SOURCE_DIR}/fuzz/fuzz_readers.cpp
  DEPS dihedra::apps dihedra::format)
target_include_directories(test_format_regressions PRIVATE ${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_SOURCE_DIR}/formats/src)
