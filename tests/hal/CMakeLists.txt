# Tests of firmware/hal: debounce, line addresses, key map and touch (MT-B),
# board files. GPIO lines on a real chip are tested on the emulated board.
marq_add_test(test_hal
  SOURCES test_debounce.cpp test_gpio.cpp test_key_map.cpp test_board_file.cpp
  LIBS marq::hal)
if(MARQ_WITH_GPIOD)
  if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2)
    target_compile_definitions(test_hal PRIVATE MARQ_TEST_GPIOD_API="2")
  else()
    target_compile_definitions(test_hal PRIVATE MARQ_TEST_GPIOD_API="1")
  endif()
endif()

# GpioLines' safe states on a fake chip: gpio_lines.cpp built with
# fake_gpio_backend.cpp in place of a libgpiod backend.
marq_add_test(test_gpio_lines
  SOURCES test_gpio_lines.cpp fake_gpio_backend.cpp
          ${PROJECT_SOURCE_DIR}/firmware/hal/src/gpio_lines.cpp
          ${PROJECT_SOURCE_DIR}/firmware/hal/src/debounce.cpp
  LIBS marq::base)
target_include_directories(test_gpio_lines PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware/hal/include ${PROJECT_SOURCE_DIR}/firmware/hal/src)

# The exhibit controller's logic (services/exhibit) on a real state store.
if(TARGET marq_exhibit)
  marq_add_test(test_exhibit SOURCES test_exhibit.cpp LIBS marq_exhibit)
  if(MARQ_WITH_DDS)
    # ... and on a real marq-stated over DDS on loopback (DDS Security on).
    marq_add_test(test_exhibit_dds SOURCES test_exhibit_dds.cpp LIBS marq_exhibit)
    target_compile_definitions(test_exhibit_dds PRIVATE
      MARQ_STATED_BINARY="$<TARGET_FILE:marq-stated>")
    add_dependencies(test_exhibit_dds marq-stated)
  endif()
endif()

# The watchdog: in-process and through marqd under a stand-in NOTIFY_SOCKET.
marq_add_test(test_watchdog SOURCES test_watchdog.cpp LIBS marq::hal FIXTURES synth_videos)
add_dependencies(test_watchdog marqd)

# Both libgpiod APIs build: the v2 backend is compiled against Debian 13's
# v2 header (scripts/fetch-libgpiod2; scripts/test fetches it).
if(NOT CMAKE_CROSSCOMPILING)
  # The same directory scripts/fetch-libgpiod2 writes to.
  set(_marq_deps_cache "$ENV{HOME}/.cache/marq/deps")
  if(DEFINED ENV{MARQ_DEPS_CACHE} AND NOT "$ENV{MARQ_DEPS_CACHE}" STREQUAL "")
    set(_marq_deps_cache "$ENV{MARQ_DEPS_CACHE}")
  endif()
  set(MARQ_GPIOD2_INCLUDE "${_marq_deps_cache}/libgpiod2/usr/include" CACHE PATH
      "libgpiod v2 headers for the v2 backend's compile check (scripts/fetch-libgpiod2)")
  add_test(NAME lint_gpiod_v2_backend_compiles
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DINCLUDE=${MARQ_GPIOD2_INCLUDE}
            -DTOP=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/gpiod_v2_compiles.cmake)
  set_tests_properties(lint_gpiod_v2_backend_compiles PROPERTIES LABELS lint)
endif()
