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
