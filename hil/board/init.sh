#!/bin/busybox sh
# /init of the HIL initramfs (installed by hil/board/make-initramfs).
# Mounts the pseudo file systems, loads the modules listed in
# /etc/hil/modules, mounts the host's 9p share (mount_tag "share") on /share,
# runs /share/scenario.sh with its output in /share/out/, and powers off;
# or, with hil.root=DISK on the kernel command line (the full board), hands
# over to systemd on that disk.
# Console markers: "@@HIL <event> <uptime>" for the host's log.
/bin/busybox --install -s
export PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin
export HOME=/root HIL_SHARE=/share HIL_OUT=/share/out

mark() { echo "@@HIL $* $(cut -d' ' -f1 /proc/uptime)"; }
halt() {
    sync
    mark poweroff
    poweroff -f
    sleep 5
    echo o >/proc/sysrq-trigger
}

mkdir -p /proc /sys /dev /tmp /run /share /root
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2>/dev/null
mount -t tmpfs tmpfs /tmp
mount -t tmpfs tmpfs /run
mkdir -p /dev/pts && mount -t devpts devpts /dev/pts
echo /sbin/modprobe >/proc/sys/kernel/modprobe
mark init

: >/tmp/modules.txt
while read -r name params; do
    case $name in '' | '#'*) continue ;; esac
    # shellcheck disable=SC2086 # params are words by design
    if modprobe "$name" $params 2>>/tmp/modules.err; then
        echo "$name ok" >>/tmp/modules.txt
    else
        echo "$name failed" >>/tmp/modules.txt
        echo "@@HIL module-failed $name"
    fi
done </etc/hil/modules
mark modules-loaded

mount -t configfs configfs /sys/kernel/config 2>/dev/null
if ! mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 share /share; then
    echo "@@HIL error: cannot mount the 9p share"
    cat /tmp/modules.txt /tmp/modules.err
    halt
fi
mkdir -p "$HIL_OUT"
cp /tmp/modules.txt /tmp/modules.err "$HIL_OUT/"
{ cat /etc/hil/board.txt; echo "uname $(uname -r)"; } >"$HIL_OUT/board.txt"

# The full board: the kernel command line names a root disk. The modules
# stay loaded (with their parameters); systemd takes over on the disk and
# its hil-scenario.service runs the scenario.
root_disk=$(sed -n 's/.*hil\.root=\([^ ]*\).*/\1/p' /proc/cmdline)
if [ -n "$root_disk" ]; then
    mkdir -p /newroot
    if ! mount -t ext4 "$root_disk" /newroot; then
        echo "@@HIL error: cannot mount the root disk $root_disk"
        halt
    fi
    umount /share
    mark switch-root
    for m in /dev /proc /sys /run; do mount --move "$m" "/newroot$m"; done
    exec switch_root /newroot /lib/systemd/systemd
fi

if [ -f /share/scenario.sh ]; then
    mark scenario-start
    (cd /share && sh /share/scenario.sh) >"$HIL_OUT/guest.log" 2>&1
    echo $? >"$HIL_OUT/status"
    mark scenario-end "status=$(cat "$HIL_OUT/status")"
else
    echo "@@HIL error: no /share/scenario.sh"
fi
dmesg >"$HIL_OUT/dmesg.txt"
halt
