marq_add_test(test_app SOURCES test_config.cpp test_frame_loop.cpp test_cli.cpp
  LIBS marq::app nlohmann_json::nlohmann_json FIXTURES synth_videos)
# The programs as users run them: exit codes, messages, written files.
marq_add_test(test_programs SOURCES test_programs.cpp
  LIBS marq::capture PNG::PNG nlohmann_json::nlohmann_json FIXTURES synth_videos
  LABELS programs)

# The built-in demo, rendered exactly as `marq replay` does on first use.
add_test(NAME generate_demo_video COMMAND ${MARQ_TEST_RENDERER} synth --demo)
set_tests_properties(generate_demo_video PROPERTIES FIXTURES_SETUP synth_videos LABELS unit
  ENVIRONMENT "MARQ_DEMO_DIR=${MARQ_GENERATED_DIR}/demo")
