# marq-stated: the shared game state server (docs/marq-stated.md).
if(NOT MARQ_WITH_DDS)
  return()
endif()

add_executable(marq-stated marq_stated_main.cpp)
target_link_libraries(marq-stated PRIVATE marq::net marq::hal)
install(TARGETS marq-stated RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/man/marq-stated.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)

configure_file(marq-stated.service.in ${CMAKE_CURRENT_BINARY_DIR}/marq-stated.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marq-stated.service DESTINATION ${MARQ_SYSTEMD_UNITDIR})
install(FILES marq-stated.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/marq)

if(BUILD_TESTING)
  find_program(MARQ_SYSTEMD_ANALYZE systemd-analyze)
  if(MARQ_SYSTEMD_ANALYZE)
    # Exposure 3.0 or less ("OK").
    add_test(NAME state_unit_exposure
      COMMAND ${MARQ_SYSTEMD_ANALYZE} security --offline=yes --threshold=30
              ${CMAKE_CURRENT_BINARY_DIR}/marq-stated.service)
    set_tests_properties(state_unit_exposure PROPERTIES LABELS "unit;services")
  endif()
endif()
