# The two instrumented builds of the suite (docs/testing.md), each in its own
# tree so the product build stays as shipped:
#   MARQ_SANITIZE: ASan + UBSan on everything; the unit tests also carry the
#     label `asan` (preset `asan`).
#   MARQ_FUZZ: clang, the libFuzzer targets of tests/fuzz only (preset `fuzz`);
#     the libraries get the fuzzer's coverage instrumentation, the targets
#     link libFuzzer (Debian's libclang-rt-14-dev).
option(MARQ_SANITIZE "Build with -fsanitize=address,undefined (the asan tree)" OFF)
option(MARQ_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the fuzz tree)" OFF)

# Every sanitizer report ends the process: a finding is a failed test, never
# a line in a log nobody reads.
set(_marq_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
if(MARQ_SANITIZE AND MARQ_FUZZ)
  message(FATAL_ERROR "MARQ_SANITIZE and MARQ_FUZZ are separate trees (presets asan, fuzz)")
endif()
if(MARQ_SANITIZE)
  add_compile_options(${_marq_sanitizers})
  add_link_options(-fsanitize=address,undefined)
endif()
if(MARQ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MARQ_FUZZ needs clang (libFuzzer): configure with the `fuzz` preset")
  endif()
  add_compile_options(${_marq_sanitizers} -fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=address,undefined)
endif()
