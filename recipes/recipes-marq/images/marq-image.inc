# What the kiosk and handheld images share: a read-only root, the data
# partition at /var/lib/marq, no login on the display, the marq services
# enabled (the systemd class enables every SYSTEMD_SERVICE by default).
#
# The distribution must use systemd: INIT_MANAGER = "systemd" (the kas
# files set it; wrynose's default already is).

LICENSE = "MIT"

inherit core-image

IMAGE_FEATURES += "read-only-rootfs"

IMAGE_INSTALL = " \
    packagegroup-core-boot \
    ${MARQ_IMAGE_PACKAGES} \
"

python () {
    if not bb.utils.contains("DISTRO_FEATURES", "systemd", True, False, d):
        raise bb.parse.SkipRecipe("the marq images need systemd: INIT_MANAGER = \"systemd\"")
}

# Provisional partition layout (boot, read-only root, data): the .wks files
# beside this file (WKS_SEARCH_PATH starts at the recipe's directory in both
# releases; wrynose refuses a wic/ folder at the top of a layer).
# The flashing work owns the final one. scarthgap's wic names the boot
# plugin bootimg-partition, wrynose's bootimg_partition.
MARQ_WKS_RELEASE = "${@'-scarthgap' if 'scarthgap' in d.getVar('LAYERSERIES_CORENAMES').split() else ''}"
WKS_FILE:rpi = "marq-raspberrypi${MARQ_WKS_RELEASE}.wks"
WKS_FILE:qemuarm64 = "marq-qemuarm64.wks"
IMAGE_FSTYPES:append:qemuarm64 = " wic"

# No login on the display: the screen belongs to marqd. getty@tty1 is
# masked and logind spawns no gettys on other VTs; the serial console keeps
# its login for service.
ROOTFS_POSTPROCESS_COMMAND += "marq_no_display_login;"
marq_no_display_login() {
    install -d ${IMAGE_ROOTFS}${sysconfdir}/systemd/system ${IMAGE_ROOTFS}${sysconfdir}/systemd/logind.conf.d
    rm -f ${IMAGE_ROOTFS}${sysconfdir}/systemd/system/getty.target.wants/getty@tty1.service
    ln -sf /dev/null ${IMAGE_ROOTFS}${sysconfdir}/systemd/system/getty@tty1.service
    printf '[Login]\nNAutoVTs=0\nReserveVT=0\n' > ${IMAGE_ROOTFS}${sysconfdir}/systemd/logind.conf.d/marq-no-vt-login.conf
}
