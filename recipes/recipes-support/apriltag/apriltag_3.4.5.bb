SUMMARY = "AprilTag visual fiducial detector"
DESCRIPTION = "libapriltag, the AprilRobotics detector library: marq's \
apriltag tracker backend (firmware/track)."
HOMEPAGE = "https://april.eecs.umich.edu/software/apriltag"
LICENSE = "BSD-2-Clause"
LIC_FILES_CHKSUM = "file://LICENSE.md;md5=a1f3be4f2bc2416cc9773098becba4fb"

# scarthgap unpacks into WORKDIR, wrynose into UNPACKDIR (marq_git.bb says why
# not UNPACKDIR ??=).
SRC_URI = "git://github.com/AprilRobotics/apriltag.git;protocol=https;branch=master;destsuffix=${BP}"
SRCREV = "94be783968e5091bcc9972c72c84fd63efce2935"
S = "${@d.getVar('UNPACKDIR') or d.getVar('WORKDIR')}/${BP}"

inherit cmake pkgconfig

# The library only: no Python wrapper (it needs numpy for the target), no
# OpenCV demos.
EXTRA_OECMAKE = " \
    -DBUILD_SHARED_LIBS=ON \
    -DBUILD_EXAMPLES=OFF \
    -DBUILD_PYTHON_WRAPPER=OFF \
    -DBUILD_TESTING=OFF \
"

FILES:${PN}-dev += "${libdir}/apriltag/cmake"
