# The Debian packages (debian/) built from this tree for the host's
# architecture by scripts/make-debs into build-deb/, lintian-clean, and
# checked for what debian/ promises (check_debs.sh). Not in cross builds:
# scripts/make-debs --arch arm64 is their package build.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package_debs
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_debs.sh ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
  set_tests_properties(package_debs PROPERTIES LABELS "package" TIMEOUT 1800)
endif()
