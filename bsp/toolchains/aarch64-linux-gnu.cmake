# Cross build for 64-bit ARM boards from a Debian 12 host with arm64
# multiarch packages (scripts/setup-cross installs them). No sysroot: the
# arm64 libraries live in /usr/lib/aarch64-linux-gnu beside the host's.
# Tests run under qemu-user through CMAKE_CROSSCOMPILING_EMULATOR.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Host programs (idlc, code generators) from the host; libraries, headers and
# CMake packages only for the target architecture.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")

# One program, not a list: with CMake 3.25 an emulator list makes
# gtest_discover_tests time out. Multiarch puts the arm64 loader at
# /lib/ld-linux-aarch64.so.1, so qemu needs no -L.
find_program(MARQ_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(MARQ_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${MARQ_QEMU_AARCH64})
endif()
