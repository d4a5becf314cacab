SUMMARY = "Eclipse Cyclone DDS, an implementation of the OMG DDS standard"
DESCRIPTION = "The C library (ddsc) for the target; cyclonedds-native builds \
the IDL compiler (idlc) that compiles IDL types on the build host."
HOMEPAGE = "https://cyclonedds.io"
LICENSE = "EPL-2.0 | BSD-3-Clause"
LIC_FILES_CHKSUM = "file://LICENSE;md5=ca2dafd1f07f3cd353d0454d3c4d9e80"

# 0.10.x: the API and wire protocol of Debian 12's cyclonedds 0.10.2, which
# marq is tested against.
# scarthgap unpacks into WORKDIR, wrynose into UNPACKDIR (marq_git.bb says why
# not UNPACKDIR ??=).
SRC_URI = "git://github.com/eclipse-cyclonedds/cyclonedds.git;protocol=https;branch=releases/0.10.x;destsuffix=${BP}"
SRCREV = "2cdd114cbd18340c606573b4cc8dc20cc161ec5a"
S = "${@d.getVar('UNPACKDIR') or d.getVar('WORKDIR')}/${BP}"

inherit cmake pkgconfig

DEPENDS = "openssl"

# No iceoryx shared memory (it pulls in a second middleware), no examples,
# tests or the ddsperf tool. Security (DDS Security plugins) needs OpenSSL.
EXTRA_OECMAKE = " \
    -DBUILD_TESTING=OFF \
    -DBUILD_EXAMPLES=OFF \
    -DBUILD_DDSPERF=OFF \
    -DENABLE_SHM=OFF \
    -DENABLE_SSL=ON \
    -DENABLE_SECURITY=ON \
    -DENABLE_LTO=OFF \
"
# The target library without idlc: consumers compile IDL with the native one.
EXTRA_OECMAKE:append:class-target = " -DBUILD_IDLC=OFF"
EXTRA_OECMAKE:append:class-native = " -DBUILD_IDLC=ON"

# Without idlc the installed CycloneDDSConfig.cmake leaves out idlc_generate().
# Install it for the target too: under CMAKE_CROSSCOMPILING it runs the idlc
# found on PATH, which is cyclonedds-native's in a consumer's recipe sysroot.
do_install:append:class-target() {
    install -d ${D}${libdir}/cmake/CycloneDDS/idlc
    install -m 0644 ${S}/cmake/Modules/Generate.cmake ${D}${libdir}/cmake/CycloneDDS/idlc/
    sed -i 's/^if(TARGET CycloneDDS::idlc)$/if(TRUE)  # idlc from the build host (meta-marq)/' \
        ${D}${libdir}/cmake/CycloneDDS/CycloneDDSConfig.cmake
    grep -q 'idlc from the build host' ${D}${libdir}/cmake/CycloneDDS/CycloneDDSConfig.cmake
}

FILES:${PN}-dev += "${libdir}/cmake"

BBCLASSEXTEND = "native nativesdk"
