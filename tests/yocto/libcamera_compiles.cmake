# Compiles the capture room's libcamera backend against the libcamera
# headers of a Debian release that brackets Yocto's versions (scarthgap
# 0.4.0, wrynose 0.6.0): scripts/fetch-libcamera SUITE puts trixie's 0.4.0 or
# forky's 0.7.2 into INCLUDE. Syntax and types only: those libraries need a
# newer glibc than this machine has. The version.h found must be VERSION, so
# the check cannot pass against some other libcamera.
# cmake -DCXX=... -DINCLUDE=... -DVERSION=0.4.0 -DTOP=... -P libcamera_compiles.cmake
set(version_h "${INCLUDE}/libcamera/version.h")
if(NOT EXISTS "${version_h}")
  message(FATAL_ERROR "no libcamera headers in ${INCLUDE}: run scripts/fetch-libcamera")
endif()
file(STRINGS "${version_h}" lines REGEX "#define LIBCAMERA_VERSION_(MAJOR|MINOR|PATCH)")
set(found "")
foreach(line IN LISTS lines)
  string(REGEX REPLACE ".*[ \t]([0-9]+)$" "\\1" number "${line}")
  list(APPEND found "${number}")
endforeach()
list(JOIN found "." found)
if(NOT found STREQUAL VERSION)
  message(FATAL_ERROR "${version_h} is libcamera ${found}, not ${VERSION}")
endif()
execute_process(
  COMMAND "${CXX}" -std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic -Wshadow -Werror
          -DMARQ_WITH_LIBCAMERA=1 -I${INCLUDE} -I${TOP}/firmware/capture/include
          -I${TOP}/firmware/capture/libcamera -I${TOP}/firmware/base/include
          -isystem /usr/include/eigen3 ${TOP}/firmware/capture/libcamera/libcamera_source.cpp
  RESULT_VARIABLE status ERROR_VARIABLE errors OUTPUT_VARIABLE output)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "libcamera_source.cpp does not compile against libcamera ${VERSION} (${INCLUDE}):\n${errors}")
endif()
message(STATUS "libcamera_source.cpp compiles against libcamera ${VERSION} (${INCLUDE})")
