# marq-gamed, the game server (docs/marq-gamed.md): the game room's server
# on marq-stated over DDS (only with MARQ_WITH_DDS). The example charts of
# the vocabulary and the venue controller are installed for game designers.
install(DIRECTORY hotspots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/marq/hotspots
        FILES_MATCHING PATTERN "*.scxml")
if(NOT MARQ_WITH_DDS)
  return()
endif()

add_executable(marq-gamed marq_gamed_main.cpp gamed_config.cpp network_game_state.cpp)
target_link_libraries(marq-gamed PRIVATE marq::game marq::net marq::hal yaml-cpp)
install(TARGETS marq-gamed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/man/marq-gamed.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)

configure_file(marq-gamed.service.in ${CMAKE_CURRENT_BINARY_DIR}/marq-gamed.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marq-gamed.service DESTINATION ${MARQ_SYSTEMD_UNITDIR})
install(FILES marq-gamed.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/marq)

if(BUILD_TESTING)
  find_program(MARQ_SYSTEMD_ANALYZE systemd-analyze)
  if(MARQ_SYSTEMD_ANALYZE)
    # Exposure 3.0 or less ("OK").
    add_test(NAME gamed_unit_exposure
      COMMAND ${MARQ_SYSTEMD_ANALYZE} security --offline=yes --threshold=30
              ${CMAKE_CURRENT_BINARY_DIR}/marq-gamed.service)
    set_tests_properties(gamed_unit_exposure PROPERTIES LABELS "unit;services")
  endif()
endif()
