# meta-marq (recipes/) against the real layers, offline (tests/yocto/check,
# docs/install.md). Host trees only: bitbake runs on the build host. Skipped
# (exit 77) when ../shared/yocto is absent.
#
# Budget: 10 minutes of CI. A cold parse of one release x machine takes
# 4.5 to 7 minutes on 2 cores, so CI checks one pair fully (wrynose,
# qemuarm64) and every kas file's configuration; `tests/yocto/check` with no
# arguments runs every pair.
# The recipe's configuration really builds: tests/yocto/recipe-options-build
# configures a cross tree of its own with EXTRA_OECMAKE's -D options as
# `bitbake -e` prints them, builds it and runs its unit tests under
# qemu-user. It is a full second cross build, so it runs by hand
# (docs/install.md), not in CTest.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

set(_yocto_check ${CMAKE_CURRENT_SOURCE_DIR}/check)

add_test(NAME yocto_kas_files
  COMMAND ${_yocto_check} scarthgap:qemuarm64 scarthgap:raspberrypi4-64 scarthgap:raspberrypi5
          wrynose:qemuarm64 wrynose:raspberrypi4-64 wrynose:raspberrypi5)
set_tests_properties(yocto_kas_files PROPERTIES
  LABELS yocto ENVIRONMENT "MARQ_YOCTO_CHECKS=kas" SKIP_RETURN_CODE 77
  TIMEOUT 600 RESOURCE_LOCK yocto_build)

add_test(NAME yocto_wrynose_qemuarm64 COMMAND ${_yocto_check} wrynose:qemuarm64)
set_tests_properties(yocto_wrynose_qemuarm64 PROPERTIES
  LABELS yocto ENVIRONMENT "MARQ_YOCTO_CHECKS=parse graph env" SKIP_RETURN_CODE 77
  TIMEOUT 1500 RESOURCE_LOCK yocto_build)

# The libcamera backend compiles against the releases that bracket Yocto's
# (scarthgap 0.4.0, wrynose 0.6.0): Debian 13's 0.4.0 and forky's 0.7.2,
# fetched by scripts/fetch-libcamera (scripts/test runs it), as the libgpiod
# v2 backend is checked in tests/hal.
set(_marq_deps_cache "$ENV{HOME}/.cache/marq/deps")
if(DEFINED ENV{MARQ_DEPS_CACHE} AND NOT "$ENV{MARQ_DEPS_CACHE}" STREQUAL "")
  set(_marq_deps_cache "$ENV{MARQ_DEPS_CACHE}")
endif()
foreach(pair trixie:0.4.0 forky:0.7.2)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 suite)
  list(GET pair 1 version)
  string(REPLACE "." "_" name "${version}")
  add_test(NAME lint_libcamera_backend_compiles_${name}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
            -DINCLUDE=${_marq_deps_cache}/libcamera-${suite}/usr/include/libcamera
            -DVERSION=${version} -DTOP=${PROJECT_SOURCE_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/libcamera_compiles.cmake)
  set_tests_properties(lint_libcamera_backend_compiles_${name} PROPERTIES LABELS "lint;yocto")
endforeach()
