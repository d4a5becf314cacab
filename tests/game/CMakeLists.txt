marq_add_test(game_test
  SOURCES test_vocabulary_charts.cpp test_game_server.cpp
  LIBS marq::game)
target_compile_definitions(game_test PRIVATE
  MARQ_HOTSPOT_DIR="${PROJECT_SOURCE_DIR}/services/game/hotspots"
  MARQ_GAME_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The real daemon killed with SIGKILL at random points over DDS on loopback
# (tests/game/kill9.py, docs/marq-gamed.md "kill -9"): 8 kills here, the
# bounded share of the 100-kill run that docs/benchmarks.md reports.
if(TARGET marq-gamed AND TARGET marq-stated AND NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME game_kill9
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/kill9.py
              --stated $<TARGET_FILE:marq-stated> --gamed $<TARGET_FILE:marq-gamed>
              --marq $<TARGET_FILE:marq> --charts ${CMAKE_CURRENT_SOURCE_DIR}/data --kills 8)
    set_tests_properties(game_kill9 PROPERTIES LABELS "game;dds;${MARQ_UNIT_LABEL}" TIMEOUT 300
      RUN_SERIAL TRUE)
  endif()
endif()
