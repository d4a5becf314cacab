cmake_minimum_required(VERSION 3.25)
project(marq VERSION 0.1.0 DESCRIPTION "AR camera appliance firmware" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CTest)  # provides BUILD_TESTING (ON by default; Yocto recipes pass OFF)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(MarqDependencies)
include(MarqRoom)
include(MarqSanitizers)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)
option(MARQ_WERROR "Treat compiler warnings as errors" OFF)
if(MARQ_WERROR)
  add_compile_options(-Werror)
endif()

include(MarqInstallDirs)
marq_refuse_install_prefix_change()

add_subdirectory(firmware)
add_subdirectory(services)
# The sanitizer tree (MARQ_SANITIZE with MARQ_FUZZ) has both the unit suite
# and the fuzz targets; MARQ_FUZZ alone, the fuzz targets only.
if(BUILD_TESTING AND (MARQ_SANITIZE OR NOT MARQ_FUZZ))
  add_subdirectory(tests)
endif()
if(MARQ_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

marq_print_summary()
