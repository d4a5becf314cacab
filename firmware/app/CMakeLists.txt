# The main loop and the daemon built on it (marqd); the marq tool that also
# runs it lives in firmware/cli.
marq_add_room(app
  SOURCES src/config.cpp src/config_check.cpp src/frame_loop.cpp src/stats.cpp src/pipeline.cpp
          src/json_output.cpp src/run.cpp src/ui_input.cpp
  PUBLIC_DEPS marq::capture marq::track marq::gfx marq::net marq::hal
  PRIVATE_DEPS marq::synth yaml-cpp nlohmann_json::nlohmann_json)
if(MARQ_WITH_DDS)
  # marqd in the shared game state (state: in the configuration).
  target_sources(marq_app PRIVATE src/device_state.cpp)
endif()

add_executable(marqd src/marqd_main.cpp)
target_link_libraries(marqd PRIVATE marq::app marq::hal)

# The reference part of docs/config.md from the configuration tables; the
# docs_config_reference test keeps the page equal to them (not installed).
add_executable(marq-config-doc src/config_doc_main.cpp)
target_link_libraries(marq-config-doc PRIVATE marq::app)

install(TARGETS marqd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/man/marqd.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
