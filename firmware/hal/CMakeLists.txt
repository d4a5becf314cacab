# Board I/O: systemd notification, GPIO lines (libgpiod), keys and touch
# (evdev), board files.
if(MARQ_WITH_GPIOD)
  # One backend per libgpiod major version; the v2 one is only compiled
  # against v2 headers (their data model is different, not a superset).
  if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2)
    set(_marq_gpio_backend src/gpio_gpiod_v2.cpp)
  else()
    set(_marq_gpio_backend src/gpio_gpiod_v1.cpp)
  endif()
else()
  set(_marq_gpio_backend src/gpio_unavailable.cpp)
endif()

marq_add_room(hal
  SOURCES src/service_notifier.cpp src/debounce.cpp src/gpio_lines.cpp ${_marq_gpio_backend}
          src/key_map.cpp src/input.cpp src/input_config.cpp src/board_file.cpp
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS yaml-cpp)
if(MARQ_WITH_SYSTEMD)
  target_link_libraries(marq_hal PRIVATE PkgConfig::LIBSYSTEMD)
  target_compile_definitions(marq_hal PRIVATE MARQ_WITH_SYSTEMD=1)
endif()
if(MARQ_WITH_GPIOD)
  target_link_libraries(marq_hal PRIVATE PkgConfig::LIBGPIOD)
endif()
