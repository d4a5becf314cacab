# The board's cache steps with their expensive tools stood in for
# (cache_steps.sh says what each case checks). Shell and the host's tools
# only: not run in cross builds.
if(NOT CMAKE_CROSSCOMPILING)
  foreach(step rootfs kernel modules busybox probes initramfs image clip libgpiod2)
    add_test(NAME hil_cache_${step}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_steps.sh ${PROJECT_SOURCE_DIR} ${step})
    set_tests_properties(hil_cache_${step} PROPERTIES LABELS "${MARQ_UNIT_LABEL};hil-cache" TIMEOUT 300)
  endforeach()
endif()
