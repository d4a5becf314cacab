# Where marq installs what systemd and udev read, fixed at configure time
# from the install prefix, the way debhelper and Yocto call CMake
# (-DCMAKE_INSTALL_PREFIX=/usr, then DESTDIR=... cmake --install):
#
#   MARQ_SYSTEMD_UNITDIR   systemd system units
#   MARQ_SYSTEMD_PRESETDIR systemd presets (which units start enabled)
#   MARQ_SYSUSERSDIR       sysusers.d (the marq system user)
#   MARQ_TMPFILESDIR       tmpfiles.d
#   MARQ_UDEVRULESDIR      udev rules
#
# With the prefix systemd itself was built for (/usr on Debian and Yocto)
# they are systemd.pc's own variables, so units land where the distribution
# keeps them (/lib/systemd/system on Debian 12). Any other prefix (the
# default /usr/local, /opt/marq) keeps everything under the prefix:
# systemd reads /usr/local/lib/systemd/system, sysusers.d and tmpfiles.d,
# but udev reads no rules under /usr/local (docs/install.md). Each is a
# cache variable a packager can override.
#
# The units name the programs by CMAKE_INSTALL_FULL_BINDIR, so an install
# into another prefix than the configured one would ship units that point
# nowhere: marq_refuse_install_prefix_change() makes that an error.

include(GNUInstallDirs)

function(_marq_systemd_pc_variable out name)
  set(value "")
  if(PKG_CONFIG_FOUND)
    execute_process(COMMAND ${PKG_CONFIG_EXECUTABLE} --variable=${name} systemd
                    OUTPUT_VARIABLE value OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE status ERROR_QUIET)
    if(NOT status EQUAL 0)
      set(value "")
    endif()
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# Under the prefix unless systemd's own prefix is the install prefix.
set(_marq_unitdir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
set(_marq_presetdir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system-preset")
set(_marq_sysusersdir "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d")
set(_marq_tmpfilesdir "${CMAKE_INSTALL_PREFIX}/lib/tmpfiles.d")
set(_marq_udevrulesdir "${CMAKE_INSTALL_PREFIX}/lib/udev/rules.d")
_marq_systemd_pc_variable(_marq_systemd_prefix prefix)
if(_marq_systemd_prefix AND CMAKE_INSTALL_PREFIX STREQUAL _marq_systemd_prefix)
  foreach(pair unitdir:systemdsystemunitdir presetdir:systemdsystempresetdir
               sysusersdir:sysusersdir tmpfilesdir:tmpfilesdir)
    string(REPLACE ":" ";" pair "${pair}")
    list(GET pair 0 ours)
    list(GET pair 1 theirs)
    _marq_systemd_pc_variable(value ${theirs})
    if(value)
      set(_marq_${ours} "${value}")
    endif()
  endforeach()
  # systemd.pc has no udev directory; udev lives beside systemd's rootprefix
  # (empty on Debian 12: /lib/udev; /usr on a merged-/usr Yocto).
  _marq_systemd_pc_variable(rootprefix rootprefix)
  set(_marq_udevrulesdir "${rootprefix}/lib/udev/rules.d")
endif()

set(MARQ_SYSTEMD_UNITDIR "${_marq_unitdir}" CACHE PATH "systemd system units (Yocto: \${systemd_system_unitdir})")
set(MARQ_SYSTEMD_PRESETDIR "${_marq_presetdir}" CACHE PATH "systemd presets")
set(MARQ_SYSUSERSDIR "${_marq_sysusersdir}" CACHE PATH "sysusers.d")
set(MARQ_TMPFILESDIR "${_marq_tmpfilesdir}" CACHE PATH "tmpfiles.d")
set(MARQ_UDEVRULESDIR "${_marq_udevrulesdir}" CACHE PATH "udev rules (Yocto: \${nonarch_base_libdir}/udev/rules.d)")

# An install whose prefix differs from the configured one is refused before
# anything is written (cmake --install BUILD --prefix OTHER).
function(marq_refuse_install_prefix_change)
  install(CODE "
    if(NOT CMAKE_INSTALL_PREFIX STREQUAL \"${CMAKE_INSTALL_PREFIX}\")
      message(FATAL_ERROR \"this tree was configured for the prefix ${CMAKE_INSTALL_PREFIX}: \"
        \"its systemd units name ${CMAKE_INSTALL_FULL_BINDIR}/marqd and its configuration \"
        \"${CMAKE_INSTALL_FULL_SYSCONFDIR}/marq. Configure with -DCMAKE_INSTALL_PREFIX=\${CMAKE_INSTALL_PREFIX} \"
        \"to install there (docs/install.md); nothing was installed.\")
    endif()" ALL_COMPONENTS)
endfunction()
