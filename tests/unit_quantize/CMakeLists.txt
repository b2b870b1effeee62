# Compression by quantized angles (Sec. 5.5): codebook, coders, the .dafq container, and the
# pipeline quantize -> decode -> flatten -> reconstruct. The coders are private headers of the
# apps module, included from modules/apps/src.
dihedra_add_test(unit_quantize
  SOURCES codebook_test.cpp coder_test.cpp dafq_test.cpp pipeline_test.cpp placement_test.cpp
  DEPS dihedra::apps dihedra::format dihedra::angles)
target_include_directories(test_unit_quantize PRIVATE ${PROJECT_SOURCE_DIR}/modules/apps/src)
