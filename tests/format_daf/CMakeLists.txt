# The .daf angle-field format: round trip, golden bytes, spec tables, rejection cases, fuzz.
# ZLIB: the tests build streams with their own crc32 (an independent encoder of the spec).
dihedra_add_test(format_daf
  SOURCES daf_test_util.cpp round_trip_test.cpp golden_test.cpp reject_test.cpp corruption_test.cpp simt_test.cpp
  DEPS dihedra::format ZLIB::ZLIB)
target_compile_definitions(test_format_daf PRIVATE DIHEDRA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
