marq_add_test(test_synth SOURCES test_synth.cpp
  LIBS marq::synth marq::capture nlohmann_json::nlohmann_json FIXTURES synth_videos)
marq_add_test(test_synth_template_markers SOURCES test_synth_template_markers.cpp
  LIBS marq::synth marq::track)
# `marq synth --templates` as users run it, tracked by `marq track` and `marq replay`.
marq_add_test(test_synth_cli_templates SOURCES test_synth_cli_templates.cpp
  LIBS marq::synth nlohmann_json::nlohmann_json)
add_dependencies(test_synth_cli_templates marq)
