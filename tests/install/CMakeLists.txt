# The tree installs as debhelper and Yocto install it: DESTDIR, the
# configured prefix, units whose programs exist, systemd-analyze verify.
find_program(MARQ_SYSTEMD_ANALYZE systemd-analyze)
if(NOT CMAKE_CROSSCOMPILING AND MARQ_SYSTEMD_ANALYZE)
  add_test(NAME install_layout
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_layout.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_INSTALL_PREFIX} ${MARQ_SYSTEMD_UNITDIR} ${MARQ_SYSUSERSDIR}
            ${MARQ_UDEVRULESDIR} ${CMAKE_INSTALL_FULL_SYSCONFDIR})
  set_tests_properties(install_layout PROPERTIES LABELS "${MARQ_UNIT_LABEL};services;install" TIMEOUT 300)
endif()
