# Inputs the fuzz targets (tests/fuzz, docs/testing.md) once crashed on, as
# found (tests/data/fuzz/TARGET-what.*): each must now be refused with a
# marq::Error naming the file and line.
marq_add_test(test_fuzz_regressions SOURCES test_fuzz_regressions.cpp
  LIBS marq::app marq::net marq::hal marq_exhibit)
# The glTF loader's header is the scene's own (gfx/scene/gltf_content.h).
target_include_directories(test_fuzz_regressions PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
