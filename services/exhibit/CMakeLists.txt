# marq-exhibitd, the exhibit controller (docs/exhibit.md): the logic is a
# library (host-tested in tests/hal), the daemon wires it to GPIO.
add_library(marq_exhibit STATIC exhibit_controller.cpp local_game_state.cpp exhibit_config.cpp)
target_include_directories(marq_exhibit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marq_exhibit PUBLIC marq::net marq::hal PRIVATE yaml-cpp)
if(MARQ_WITH_DDS)
  # state.enabled: the museum's state server (marq-stated) over DDS.
  target_sources(marq_exhibit PRIVATE network_game_state.cpp)
endif()

add_executable(marq-exhibitd marq_exhibitd_main.cpp)
target_link_libraries(marq-exhibitd PRIVATE marq_exhibit marq::base)
install(TARGETS marq-exhibitd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/man/marq-exhibitd.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)

configure_file(marq-exhibitd.service.in ${CMAKE_CURRENT_BINARY_DIR}/marq-exhibitd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marq-exhibitd.service DESTINATION ${MARQ_SYSTEMD_UNITDIR})
install(FILES marq-exhibitd.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/marq)
install(FILES marq-exhibitd.sysusers DESTINATION ${MARQ_SYSUSERSDIR}
        RENAME marq-exhibitd.conf)
install(FILES 60-marq-gpio.rules DESTINATION ${MARQ_UDEVRULESDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bsp/boards/ DESTINATION ${CMAKE_INSTALL_DATADIR}/marq/boards
        FILES_MATCHING PATTERN "*.yaml")

if(BUILD_TESTING)
  find_program(MARQ_SYSTEMD_ANALYZE systemd-analyze)
  if(MARQ_SYSTEMD_ANALYZE)
    # Exposure 3.0 or less ("OK").
    add_test(NAME exhibit_unit_exposure
      COMMAND ${MARQ_SYSTEMD_ANALYZE} security --offline=yes --threshold=30
              ${CMAKE_CURRENT_BINARY_DIR}/marq-exhibitd.service)
    set_tests_properties(exhibit_unit_exposure PROPERTIES LABELS "unit;services")
  endif()
endif()
