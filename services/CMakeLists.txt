install(FILES marqd.service DESTINATION ${MARQ_SYSTEMD_UNITDIR})
install(FILES marq.sysusers DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d RENAME marq.conf)
install(FILES marqd.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/marq)
