# systemd units name the installed programs by their real prefix (/usr on
# Yocto and Debian, /usr/local by default).
configure_file(marqd.service.in ${CMAKE_CURRENT_BINARY_DIR}/marqd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marqd.service DESTINATION ${MARQ_SYSTEMD_UNITDIR})
install(FILES marq.sysusers DESTINATION ${MARQ_SYSUSERSDIR} RENAME marq.conf)
install(FILES marqd.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/marq)
# marq-stated, the shared game state server (only with MARQ_WITH_DDS).
add_subdirectory(state)
# marq-exhibitd, the exhibit controller (switches, hands-on exhibit modes).
add_subdirectory(exhibit)

if(BUILD_TESTING)
  find_program(MARQ_SYSTEMD_ANALYZE systemd-analyze)
  if(MARQ_SYSTEMD_ANALYZE)
    # Exposure 3.0 or less ("OK"); the unit measured 1.9 when written.
    add_test(NAME service_unit_exposure
      COMMAND ${MARQ_SYSTEMD_ANALYZE} security --offline=yes --threshold=30
              ${CMAKE_CURRENT_BINARY_DIR}/marqd.service)
    set_tests_properties(service_unit_exposure PROPERTIES LABELS "unit;services")
  endif()
endif()
