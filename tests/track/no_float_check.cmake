# Compiles the marq tracker's fixed-point translation units for aarch64 with
# -mgeneral-regs-only: the compiler refuses any floating point in them, which
# proves the hot path is integer-only. Skipped without a cross
# compiler (the test's SKIP_REGULAR_EXPRESSION matches the message).
if(NOT COMPILER)
  message("no aarch64 cross compiler: skipped")
  return()
endif()
string(REPLACE "|" ";" SOURCES "${SOURCES}")
foreach(source IN LISTS SOURCES)
  execute_process(
    COMMAND ${COMPILER} -std=c++20 -O2 -mgeneral-regs-only -I${TOP}/firmware/track/include
            -I${TOP}/firmware/base/include
            -I${TOP}/firmware/track -c ${TOP}/${source} -o ${OUT}/no_float_check.o
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${source} does not compile without floating point:\n${err}")
  endif()
  message("${source}: integer only")
endforeach()
