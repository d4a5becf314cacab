marq_add_room(hal
  SOURCES src/service_notifier.cpp
  PUBLIC_DEPS marq::base)
if(MARQ_WITH_SYSTEMD)
  target_link_libraries(marq_hal PRIVATE PkgConfig::LIBSYSTEMD)
  target_compile_definitions(marq_hal PRIVATE MARQ_WITH_SYSTEMD=1)
endif()
