# Fails if any C++ file is not formatted as .clang-format says.
file(GLOB_RECURSE sources
  "${TOP}/firmware/*.cpp" "${TOP}/firmware/*.h" "${TOP}/services/*.cpp" "${TOP}/services/*.h"
  "${TOP}/tests/*.cpp" "${TOP}/tests/*.h")
execute_process(COMMAND "${CLANG_FORMAT}" --dry-run -Werror ${sources}
  RESULT_VARIABLE rc ERROR_VARIABLE diagnostics)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "clang-format: these files need formatting (run clang-format -i):\n${diagnostics}")
endif()
list(LENGTH sources count)
message(STATUS "clang-format: ${count} files formatted")
