SUMMARY = "Header-only C++11 glTF 2.0 loader, built as a static library"
DESCRIPTION = "tinygltf as a library with the tinygltf.pc that Debian's \
libtinygltf-dev ships: marq's glTF scene content (firmware/gfx)."
HOMEPAGE = "https://github.com/syoyo/tinygltf"
LICENSE = "MIT"
LIC_FILES_CHKSUM = "file://LICENSE;md5=82f6e601fc2fd27cbf55d6f5f176d017"

# scarthgap unpacks into WORKDIR, wrynose into UNPACKDIR (marq_git.bb says why
# not UNPACKDIR ??=).
SRC_URI = "git://github.com/syoyo/tinygltf.git;protocol=https;branch=release;destsuffix=${BP}"
SRCREV = "fda7422022ff058b1b7b501d373a97b1cc377bfd"
S = "${@d.getVar('UNPACKDIR') or d.getVar('WORKDIR')}/${BP}"

inherit cmake

# The library (tiny_gltf.cc holds the implementation), not header-only, so
# consumers need no TINYGLTF_IMPLEMENTATION; its bundled json.hpp and
# stb_image headers install beside tiny_gltf.h, which includes them.
# Static: upstream sets no SONAME (Debian adds one by patch), and an
# unversioned shared library cannot be packaged for the target.
EXTRA_OECMAKE = " \
    -DBUILD_SHARED_LIBS=OFF \
    -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
    -DTINYGLTF_HEADER_ONLY=OFF \
    -DTINYGLTF_INSTALL=ON \
    -DTINYGLTF_BUILD_LOADER_EXAMPLE=OFF \
"

# Upstream installs a CMake package only; marq, like Debian's users, finds
# tinygltf through pkg-config.
do_install:append() {
    install -d ${D}${libdir}/pkgconfig
    cat > ${D}${libdir}/pkgconfig/tinygltf.pc <<PC
prefix=${prefix}
includedir=${includedir}
libdir=${libdir}

Name: TinyGLTF
Description: glTF loader and saver library
Version: ${PV}
Cflags: -I\${includedir}
Libs: -L\${libdir} -ltinygltf
PC
}

FILES:${PN}-dev += "${libdir}/cmake"
# Headers and a static library only: consumers depend on tinygltf-dev and
# tinygltf-staticdev at build time and on nothing at run time.
ALLOW_EMPTY:${PN} = "1"
