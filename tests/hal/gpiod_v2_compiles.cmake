# Compiles firmware/hal's libgpiod v2 backend (the one Yocto's images use)
# against the real v2 header, which Debian 12 does not ship:
# scripts/fetch-libgpiod2 puts Debian 13's into INCLUDE. Syntax and types
# only: the v2 library needs a newer glibc than this machine has.
# cmake -DCXX=... -DINCLUDE=... -DTOP=... -P gpiod_v2_compiles.cmake
if(NOT EXISTS "${INCLUDE}/gpiod.h")
  message(FATAL_ERROR "no libgpiod v2 header in ${INCLUDE}: run scripts/fetch-libgpiod2")
endif()
file(STRINGS "${INCLUDE}/gpiod.h" v2_marker REGEX "gpiod_line_request_get_fd")
if(NOT v2_marker)
  message(FATAL_ERROR "${INCLUDE}/gpiod.h is not the libgpiod v2 API")
endif()
execute_process(
  COMMAND "${CXX}" -std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic -Wshadow -Werror
          -I${INCLUDE} -I${TOP}/firmware/hal/include -I${TOP}/firmware/hal/src
          -I${TOP}/firmware/base/include -isystem /usr/include/eigen3
          ${TOP}/firmware/hal/src/gpio_gpiod_v2.cpp
  RESULT_VARIABLE status ERROR_VARIABLE errors OUTPUT_VARIABLE output)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "gpio_gpiod_v2.cpp does not compile against ${INCLUDE}/gpiod.h:\n${errors}")
endif()
message(STATUS "gpio_gpiod_v2.cpp compiles against the libgpiod v2 header in ${INCLUDE}")
