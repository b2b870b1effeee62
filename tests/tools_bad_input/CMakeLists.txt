# Every executable against a table of bad inputs (issue 10): exit code, one error line, no output.
# daf_test_util.cpp: the byte-level helpers of the .daf tests (chunk map, CRC repair).
dihedra_add_test(tools_bad_input
  SOURCES bad_input_test.cpp ${PROJECT_SOURCE_DIR}/tests/format_daf/daf_test_util.cpp
  DEPS dihedra::format ZLIB::ZLIB)
target_include_directories(test_tools_bad_input PRIVATE ${PROJECT_SOURCE_DIR}/tests/format_daf)
target_compile_definitions(test_tools_bad_input PRIVATE DIHEDRA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
