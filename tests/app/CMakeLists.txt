marq_add_test(test_app SOURCES test_config.cpp test_config_check.cpp test_frame_loop.cpp test_run_loop.cpp
                        test_marqd_stall.cpp
  LIBS marq::app nlohmann_json::nlohmann_json FIXTURES synth_videos)
add_dependencies(test_app marqd)
# marqd in the shared game state, against a real marq-stated on loopback.
if(MARQ_WITH_DDS)
  marq_add_test(test_marqd_state SOURCES test_marqd_state.cpp
    LIBS marq::app marq_test_alloc_counter nlohmann_json::nlohmann_json FIXTURES synth_videos)
  target_compile_definitions(test_marqd_state PRIVATE
    MARQ_STATED_BINARY="$<TARGET_FILE:marq-stated>")
  add_dependencies(test_marqd_state marq-stated marqd)
endif()
# The programs as users run them: exit codes, messages, written files.
marq_add_test(test_programs SOURCES test_programs.cpp
  LIBS marq::capture PNG::PNG nlohmann_json::nlohmann_json FIXTURES synth_videos)
target_compile_definitions(test_programs PRIVATE MARQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every program's --help, --version and usage errors (exit code 2).
marq_add_test(test_command_lines SOURCES test_command_lines.cpp)
target_compile_definitions(test_command_lines PRIVATE
  MARQ_PROJECT_VERSION="${PROJECT_VERSION}"
  MARQ_EXHIBITD_BINARY="$<TARGET_FILE:marq-exhibitd>"
  MARQ_CONFIG_DOC_BINARY="$<TARGET_FILE:marq-config-doc>")
add_dependencies(test_command_lines marq marqd marq-exhibitd marq-config-doc)
if(MARQ_WITH_DDS)
  target_compile_definitions(test_command_lines PRIVATE
    MARQ_STATED_BINARY="$<TARGET_FILE:marq-stated>")
  add_dependencies(test_command_lines marq-stated)
endif()
if(TARGET marq-consoled)
  target_compile_definitions(test_command_lines PRIVATE
    MARQ_CONSOLED_BINARY="$<TARGET_FILE:marq-consoled>")
  add_dependencies(test_command_lines marq-consoled)
endif()

# The built-in demo, rendered exactly as `marq replay` does on first use.
add_test(NAME generate_demo_video COMMAND ${MARQ_TEST_RENDERER} synth --demo)
set_tests_properties(generate_demo_video PROPERTIES FIXTURES_SETUP synth_videos LABELS "${MARQ_UNIT_LABEL}"
  ENVIRONMENT "MARQ_DEMO_DIR=${MARQ_GENERATED_DIR}/demo")

# docs/config.md's reference equals what the configuration tables generate.
add_test(NAME docs_config_reference
  COMMAND marq-config-doc --check ${PROJECT_SOURCE_DIR}/docs/config.md)
set_tests_properties(docs_config_reference PROPERTIES LABELS "${MARQ_UNIT_LABEL}")

# The soak, 5 minutes in CI: `marq soak` on the demo video for
# MARQ_SOAK_SECONDS, failing when resident memory grows after the warm-up or
# a descriptor leaks. Host only and not in the sanitizer tree: under
# qemu-user or ASan it would measure the emulator or the sanitizer.
# `ctest -L soak` runs it alone; -DMARQ_SOAK_SECONDS=30 shortens it.
if(NOT CMAKE_CROSSCOMPILING AND NOT MARQ_SANITIZE)
  set(MARQ_SOAK_SECONDS 300 CACHE STRING "length of the soak test (CTest label soak), seconds")
  add_test(NAME soak COMMAND marq soak --duration ${MARQ_SOAK_SECONDS})
  math(EXPR marq_soak_timeout "${MARQ_SOAK_SECONDS} + 120")
  set_tests_properties(soak PROPERTIES LABELS soak TIMEOUT ${marq_soak_timeout}
    FIXTURES_REQUIRED synth_videos ENVIRONMENT "MARQ_DEMO_DIR=${MARQ_GENERATED_DIR}/demo")
endif()
