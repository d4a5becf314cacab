# The instrumented build of the suite (docs/testing.md), in its own tree so
# the product build stays as shipped. The preset `sanitize` (build-sanitize/,
# clang) turns both on, so one build of the libraries serves both runs:
#   MARQ_SANITIZE: ASan + UBSan on everything; the unit tests also carry the
#     label `asan`.
#   MARQ_FUZZ: clang, the libFuzzer targets of tests/fuzz (label `fuzz`); the
#     libraries get the fuzzer's coverage instrumentation (its callbacks are
#     no-ops in the ASan runtime when libFuzzer is not linked, as in the unit
#     tests), the targets link libFuzzer (Debian's libclang-rt-14-dev).
#     Alone (without MARQ_SANITIZE) the tree has the fuzz targets only.
option(MARQ_SANITIZE "Build with -fsanitize=address,undefined (the sanitizer tree)" OFF)
option(MARQ_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the sanitizer tree)" OFF)

# Every sanitizer report ends the process: a finding is a failed test, never
# a line in a log nobody reads.
set(_marq_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
if(MARQ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MARQ_FUZZ needs clang (libFuzzer): configure with the `sanitize` preset")
  endif()
  add_compile_options(${_marq_sanitizers} -fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=address,undefined)
elseif(MARQ_SANITIZE)
  add_compile_options(${_marq_sanitizers})
  add_link_options(-fsanitize=address,undefined)
endif()
